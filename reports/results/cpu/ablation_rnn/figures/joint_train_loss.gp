set terminal pngcairo size 800,500 noenhanced font 'DejaVu Sans,10'
set output 'joint_train_loss.png.tmp'
set title "Joint training: training loss"
set grid
set yrange [0.107042986:0.608998572]
set xlabel "epoch"
set ylabel "training loss"
set key outside bottom center vertical
plot \
  "joint_train_loss.dat" index 0 using 1:3:4 with filledcurves lc rgb '#0072B2' fs transparent solid 0.2 noborder notitle, \
  "joint_train_loss.dat" index 0 using 1:2 with linespoints lc rgb '#0072B2' lw 2 pt 7 ps 0.6 title "CARNet-128, GRU (n=5)", \
  "joint_train_loss.dat" index 1 using 1:3:4 with filledcurves lc rgb '#D55E00' fs transparent solid 0.2 noborder notitle, \
  "joint_train_loss.dat" index 1 using 1:2 with linespoints lc rgb '#D55E00' lw 2 pt 7 ps 0.6 title "CARNet-128, LSTM (n=5)"
