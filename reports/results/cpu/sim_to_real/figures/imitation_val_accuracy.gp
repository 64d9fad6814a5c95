set terminal pngcairo size 800,500 noenhanced font 'DejaVu Sans,10'
set output 'imitation_val_accuracy.png.tmp'
set title "Imitation on the real domain: validation accuracy"
set grid
set xlabel "epoch"
set ylabel "validation accuracy %"
set key outside bottom center vertical
plot \
  "imitation_val_accuracy.dat" index 0 using 1:3:4 with filledcurves lc rgb '#0072B2' fs transparent solid 0.2 noborder notitle, \
  "imitation_val_accuracy.dat" index 0 using 1:2 with linespoints lc rgb '#0072B2' lw 2 pt 7 ps 0.6 title "CARNet (latent size = 128), real data only (n=5)", \
  "imitation_val_accuracy.dat" index 1 using 1:3:4 with filledcurves lc rgb '#D55E00' fs transparent solid 0.2 noborder notitle, \
  "imitation_val_accuracy.dat" index 1 using 1:2 with linespoints lc rgb '#D55E00' lw 2 pt 7 ps 0.6 title "CARNet (latent size = 128), simulation to real (n=5)", \
  "imitation_val_accuracy.dat" index 2 using 1:3:4 with filledcurves lc rgb '#009E73' fs transparent solid 0.2 noborder notitle, \
  "imitation_val_accuracy.dat" index 2 using 1:2 with linespoints lc rgb '#009E73' lw 2 pt 7 ps 0.6 title "CARNet (latent size = 128), simulation to real, equal real-domain budget (n=5)"
