set terminal pngcairo size 800,300 noenhanced font 'DejaVu Sans,10'
set output 'claims.png.tmp'
set title "The paper's claims on its own scale"
set grid
set xlabel "our effect / the paper's effect (no-gain claims: / the equivalence margin)"
set xrange [-3:4]
set yrange [5.5:0.5]
set ytics scale 0
set grid noytics
set key outside bottom center horizontal samplen 2
set tmargin 4
set arrow from 0, graph 0 to 0, graph 1 nohead dt 2 lc rgb '#808080'
set label "none" at 0, graph 1 offset 0, 0.7 center
set arrow from 1, graph 0 to 1, graph 1 nohead dt 2 lc rgb '#808080'
set label "paper / margin" at 1, graph 1 offset 0, 0.7 center
set arrow from -1, graph 0 to -1, graph 1 nohead dt 2 lc rgb '#808080'
set label "-margin" at -1, graph 1 offset 0, 0.7 center
plot \
  "claims.dat" using ($6 == 0 ? $3 : 1/0):1:4:5:ytic(2) with xerrorbars pt 7 ps 1.2 lw 2 lc rgb '#009E73' title "reproduced", \
  "claims.dat" using ($6 == 1 ? $3 : 1/0):1:4:5:ytic(2) with xerrorbars pt 7 ps 1.2 lw 2 lc rgb '#808080' title "inconclusive", \
  "claims.dat" using ($6 == 2 ? $3 : 1/0):1:4:5:ytic(2) with xerrorbars pt 7 ps 1.2 lw 2 lc rgb '#E69F00' title "not reproduced", \
  "claims.dat" using ($6 == 3 ? $3 : 1/0):1:4:5:ytic(2) with xerrorbars pt 7 ps 1.2 lw 2 lc rgb '#D55E00' title "contradicted"
