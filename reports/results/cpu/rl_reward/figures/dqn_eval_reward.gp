set terminal pngcairo size 800,500 noenhanced font 'DejaVu Sans,10'
set output 'dqn_eval_reward.png.tmp'
set title "DQN learning curves: mean evaluation reward (mean +- std over seeds; dashed: references)"
set grid
set xlabel "agent steps"
set ylabel "mean episode reward"
set key outside bottom center vertical
plot \
  "dqn_eval_reward.dat" index 0 using 1:3:4 with filledcurves lc rgb '#0072B2' fs transparent solid 0.2 noborder notitle, \
  "dqn_eval_reward.dat" index 0 using 1:2 with linespoints lc rgb '#0072B2' lw 2 pt 7 ps 0.6 title "World Models (n=5)", \
  "dqn_eval_reward.dat" index 1 using 1:3:4 with filledcurves lc rgb '#D55E00' fs transparent solid 0.2 noborder notitle, \
  "dqn_eval_reward.dat" index 1 using 1:2 with linespoints lc rgb '#D55E00' lw 2 pt 7 ps 0.6 title "CARNet (latent size = 128) (n=5)", \
  1250.98488 with lines dt 2 lw 1.5 lc rgb '#404040' title "Reference: autopilot (continuous controls; the expert that records the datasets)", \
  477.945303 with lines dt 3 lw 1.5 lc rgb '#808080' title "Reference: autopilot through the 9 action classes", \
  241.461332 with lines dt 4 lw 1.5 lc rgb '#a0a0a0' title "Reference: uniformly random over the 9 actions (n=5)"
