# Error against rays, fixed and adaptive sampling (bench/bench_adaptive_ao.py --csv).
#   rm -f docs/adaptive-rays.csv
#   python3 bench/bench_adaptive_ao.py --csv docs/adaptive-rays.csv
#   python3 bench/bench_adaptive_ao.py --soft-shadows --reference 16384 --csv docs/adaptive-rays.csv
#   python3 bench/bench_adaptive_ao.py --bounces --reference 16384 --csv docs/adaptive-rays.csv
#   gnuplot docs/adaptive-rays.gp
if (!exists("csv")) csv = 'docs/adaptive-rays.csv'
if (!exists("out")) out = 'docs/adaptive-rays.png'
set terminal pngcairo size 1600,420 font ",10"
set output out
set datafile separator ","
set logscale xy
set grid
set format y "%g"
set key top right
set xlabel "rays per vertex"
set ylabel "RMS error (8-bit steps)"
# Each case's rows of each kind together, by rays, so that their points join.
data = "< sort -t, -k1,1 -k2,2 -k3,3g " . csv
set multiplot layout 1,4
do for [c in "ao_sphere-over-plane ao_armadillo cornell_soft_shadows cornell_bounces"] {
  name = c
  name = name[1:strstrt(name, "_") - 1] . " " . name[strstrt(name, "_") + 1:]
  if (c eq "cornell_soft_shadows") { name = "cornell soft shadows" }
  set title name
  plot data using (strcol(1) eq name && strcol(2) eq "fixed" ? $3 : NaN):4 with linespoints pt 7 title "fixed (low-discrepancy)", \
       ''  using (strcol(1) eq name && strcol(2) eq "adaptive" ? $3 : NaN):4 with linespoints pt 5 title "adaptive (--noise E)", \
       ''  using (strcol(1) eq name && strcol(2) eq "iid" ? $3 : NaN):4 with linespoints pt 9 title "fixed random (closed form)"
}
unset multiplot
