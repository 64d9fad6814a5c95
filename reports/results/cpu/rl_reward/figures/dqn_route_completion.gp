set terminal pngcairo size 800,500 noenhanced font 'DejaVu Sans,10'
set output 'dqn_route_completion.png.tmp'
set title "DQN: route completion in evaluation (mean +- std over seeds; dashed: references)"
set grid
set xlabel "agent steps"
set ylabel "route completion"
set key outside bottom center vertical
plot \
  "dqn_route_completion.dat" index 0 using 1:3:4 with filledcurves lc rgb '#0072B2' fs transparent solid 0.2 noborder notitle, \
  "dqn_route_completion.dat" index 0 using 1:2 with linespoints lc rgb '#0072B2' lw 2 pt 7 ps 0.6 title "World Models (n=5)", \
  "dqn_route_completion.dat" index 1 using 1:3:4 with filledcurves lc rgb '#D55E00' fs transparent solid 0.2 noborder notitle, \
  "dqn_route_completion.dat" index 1 using 1:2 with linespoints lc rgb '#D55E00' lw 2 pt 7 ps 0.6 title "CARNet (latent size = 128) (n=5)", \
  0.55084137 with lines dt 2 lw 1.5 lc rgb '#404040' title "Reference: autopilot (continuous controls; the expert that records the datasets)", \
  0.213633213 with lines dt 3 lw 1.5 lc rgb '#808080' title "Reference: autopilot through the 9 action classes", \
  0.146630571 with lines dt 4 lw 1.5 lc rgb '#a0a0a0' title "Reference: uniformly random over the 9 actions (n=5)"
