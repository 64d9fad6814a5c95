set terminal pngcairo size 800,500 noenhanced font 'DejaVu Sans,10'
set output 'joint_gap.png.tmp'
set title "Joint training: validation - training loss per epoch (y axis fitted from epoch 10)"
set grid
set yrange [-0.111159005:0.187229409]
set xlabel "epoch"
set ylabel "validation - training loss"
set key outside bottom center vertical
plot \
  "joint_gap.dat" index 0 using 1:3:4 with filledcurves lc rgb '#0072B2' fs transparent solid 0.2 noborder notitle, \
  "joint_gap.dat" index 0 using 1:2 with linespoints lc rgb '#0072B2' lw 2 pt 7 ps 0.6 title "CARNet-128, GRU (n=5)", \
  "joint_gap.dat" index 1 using 1:3:4 with filledcurves lc rgb '#D55E00' fs transparent solid 0.2 noborder notitle, \
  "joint_gap.dat" index 1 using 1:2 with linespoints lc rgb '#D55E00' lw 2 pt 7 ps 0.6 title "CARNet-128, LSTM (n=5)"
