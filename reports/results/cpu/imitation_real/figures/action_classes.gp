set terminal pngcairo size 800,500 noenhanced font 'DejaVu Sans,10'
set output 'action_classes.png.tmp'
set title "Action classes per split (windows)"
set grid
set ylabel "fraction of windows"
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set yrange [0:0.461521739]
set xtics rotate by -30 left
set key outside right top
plot \
  "action_classes.dat" using 2:xtic(1) lc rgb '#0072B2' title "train (38640)", \
  '' using 3 lc rgb '#D55E00' title "val (8280)", \
  '' using 4 lc rgb '#009E73' title "test (8280)"
