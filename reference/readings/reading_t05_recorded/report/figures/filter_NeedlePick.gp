# dspbench report v1 fnv1a64=038ca9a99885ece6
set encoding utf8
set terminal pngcairo size 900,560 font 'DejaVu Sans,11'
set output 'filter_NeedlePick.png'
set title 'NeedlePick: filter recall and accuracy along stage 2, (25,25), online'
set xlabel 'stage-2 step'
set ylabel 'fraction'
set yrange [0:1.05]
set key bottom right
set grid
set datafile missing 'NaN'
plot 'filter_NeedlePick.dat' index 0 using 1:2 with linespoints lw 2 lc 1 dt 1 title 'recall, Gaussian (3 runs)', '' index 0 using 1:3 with linespoints lw 2 lc 1 dt 2 title 'accuracy, Gaussian'
set terminal pdfcairo size 6in,3.7in font 'DejaVu Sans,9'
set output 'filter_NeedlePick.pdf'
replot
unset output
