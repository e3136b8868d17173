# Run time against error for AO and soft shadows (bench_rays --convergence).
#   gnuplot -e "csv='docs/rays-convergence.csv'; out='docs/rays-convergence.png'" docs/rays-convergence.gp
if (!exists("csv")) csv = 'docs/rays-convergence.csv'
if (!exists("out")) out = 'docs/rays-convergence.png'
set terminal pngcairo size 1200,500 font ",10"
set output out
set datafile separator ","
set logscale xy
set grid
set format y "%g"
set key bottom left
set xlabel "trace time (s, all cores)"
set ylabel "abs error per vertex vs 4096 samples"
set multiplot layout 1,2
do for [p in "ao soft_shadows"] {
  set title (p eq "ao" ? "Ambient occlusion" : "Soft shadows (sphere light)")
  plot csv using (strcol(1) eq p ? $3 : NaN):5 with linespoints pt 7 title "max", \
       ''  using (strcol(1) eq p ? $3 : NaN):6 with linespoints pt 5 title "mean", \
       ''  using (strcol(1) eq p ? $3 : NaN):7 with linespoints pt 9 title "mean, partly visible vertices", \
       ''  using (strcol(1) eq p ? $3 : NaN):5:(sprintf("%d", $2)) with labels offset 0,1 notitle
}
unset multiplot
