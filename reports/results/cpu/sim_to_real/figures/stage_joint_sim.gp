set terminal pngcairo size 800,500 noenhanced font 'DejaVu Sans,10'
set output 'stage_joint_sim.png.tmp'
set title "Stage joint_sim (carnet_joint): validation loss"
set grid
set xlabel "epoch"
set ylabel "validation loss"
set key outside bottom center vertical
plot \
  "stage_joint_sim.dat" index 0 using 1:3:4 with filledcurves lc rgb '#0072B2' fs transparent solid 0.2 noborder notitle, \
  "stage_joint_sim.dat" index 0 using 1:2 with linespoints lc rgb '#0072B2' lw 2 pt 7 ps 0.6 title "CARNet (latent size = 128), simulation to real (n=5)"
