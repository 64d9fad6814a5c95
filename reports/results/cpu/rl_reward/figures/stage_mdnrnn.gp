set terminal pngcairo size 800,500 noenhanced font 'DejaVu Sans,10'
set output 'stage_mdnrnn.png.tmp'
set title "Stage mdnrnn (wm_mdnrnn): validation loss"
set grid
set xlabel "epoch"
set ylabel "validation loss"
set key outside bottom center vertical
plot \
  "stage_mdnrnn.dat" index 0 using 1:3:4 with filledcurves lc rgb '#0072B2' fs transparent solid 0.2 noborder notitle, \
  "stage_mdnrnn.dat" index 0 using 1:2 with linespoints lc rgb '#0072B2' lw 2 pt 7 ps 0.6 title "World Models (n=5)"
