set terminal pngcairo size 1000,700 noenhanced
set output 'docs/kernel-error.png'
set datafile separator ','
set logscale xy
set grid
set key outside right
set xlabel 'run time, ms per million vertices (1 thread)'
set ylabel 'max abs error vs double reference (any channel, before quantization)'
set title 'litbake kernel variants: run time against error'
err(r,g,b,a) = (m = r > g ? r : g, m = m > b ? m : b, m = m > a ? m : a, m < 1e-9 ? 1e-9 : m)
plot for [v in 'double exact fast scalar'] 'docs/kernel-variants.csv' using (strcol(1) eq v ? 1e9*$4/$3 : 1/0):(err($6,$7,$8,$9)) with points pointsize 1.6 title v, \
     'docs/kernel-variants.csv' using (1e9*$4/$3):(err($6,$7,$8,$9)):(strcol(1) eq 'exact' ? strcol(2) : '') with labels offset 0.8,0.8 font ',8' notitle
