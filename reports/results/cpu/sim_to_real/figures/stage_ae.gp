set terminal pngcairo size 800,500 noenhanced font 'DejaVu Sans,10'
set output 'stage_ae.png.tmp'
set title "Stage ae (ae_pretrain): validation 1 - MS-SSIM"
set grid
set xlabel "epoch"
set ylabel "validation 1 - MS-SSIM"
set key outside bottom center vertical
plot \
  "stage_ae.dat" index 0 using 1:3:4 with filledcurves lc rgb '#0072B2' fs transparent solid 0.2 noborder notitle, \
  "stage_ae.dat" index 0 using 1:2 with linespoints lc rgb '#0072B2' lw 2 pt 7 ps 0.6 title "CARNet (latent size = 128), real data only (n=5)", \
  "stage_ae.dat" index 1 using 1:3:4 with filledcurves lc rgb '#D55E00' fs transparent solid 0.2 noborder notitle, \
  "stage_ae.dat" index 1 using 1:2 with linespoints lc rgb '#D55E00' lw 2 pt 7 ps 0.6 title "CARNet (latent size = 128), simulation to real, equal real-domain budget (n=5)"
