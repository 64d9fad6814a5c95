set terminal pngcairo size 800,500 noenhanced font 'DejaVu Sans,10'
set output 'dqn_route_completion.png.tmp'
set title "DQN: route completion of the evaluation episodes (mean +- std over seeds)"
set grid
set xlabel "agent steps"
set ylabel "route completion"
set key outside bottom center vertical
plot \
  "dqn_route_completion.dat" index 0 using 1:3:4 with filledcurves lc rgb '#0072B2' fs transparent solid 0.2 noborder notitle, \
  "dqn_route_completion.dat" index 0 using 1:2 with linespoints lc rgb '#0072B2' lw 2 pt 7 ps 0.6 title "World Models (n=3)", \
  "dqn_route_completion.dat" index 1 using 1:3:4 with filledcurves lc rgb '#D55E00' fs transparent solid 0.2 noborder notitle, \
  "dqn_route_completion.dat" index 1 using 1:2 with linespoints lc rgb '#D55E00' lw 2 pt 7 ps 0.6 title "CARNet (latent size = 128) (n=3)"
