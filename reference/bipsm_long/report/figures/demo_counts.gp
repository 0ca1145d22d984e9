# dspbench report v1 fnv1a64=14177811d37067f5
set encoding utf8
set terminal pngcairo size 900,560 font 'DejaVu Sans,11'
set output 'demo_counts.png'
set title 'Success against the number of clean episodes'
set xlabel 'clean episodes'
set ylabel 'success rate (IQM over runs x tasks, 95% CI)'
set yrange [0:1.05]
set xrange [0:110]
set key bottom right
set grid
set datafile missing 'NaN'
plot 'demo_counts.dat' using 1:2:3:4 with yerrorlines lw 2 title 'BC', '' using 1:5:6:7 with yerrorlines lw 2 title 'DSP'
set terminal pdfcairo size 6in,3.7in font 'DejaVu Sans,9'
set output 'demo_counts.pdf'
replot
unset output
