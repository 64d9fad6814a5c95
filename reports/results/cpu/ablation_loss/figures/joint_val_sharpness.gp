set terminal pngcairo size 800,500 noenhanced font 'DejaVu Sans,10'
set output 'joint_val_sharpness.png.tmp'
set title "Joint training: sharpness ratio of the validation reconstructions (share of the frames' gradient energy kept)"
set grid
set xlabel "epoch"
set ylabel "validation sharpness ratio"
set key outside bottom center vertical
plot \
  "joint_val_sharpness.dat" index 0 using 1:3:4 with filledcurves lc rgb '#0072B2' fs transparent solid 0.2 noborder notitle, \
  "joint_val_sharpness.dat" index 0 using 1:2 with linespoints lc rgb '#0072B2' lw 2 pt 7 ps 0.6 title "CARNet-128, MS-SSIM loss (n=5)", \
  "joint_val_sharpness.dat" index 1 using 1:3:4 with filledcurves lc rgb '#D55E00' fs transparent solid 0.2 noborder notitle, \
  "joint_val_sharpness.dat" index 1 using 1:2 with linespoints lc rgb '#D55E00' lw 2 pt 7 ps 0.6 title "CARNet-128, MSE loss (n=5)"
