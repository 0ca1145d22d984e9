# dspbench report v1 fnv1a64=440d01a2b1fffa04
set encoding utf8
set terminal pngcairo size 900,560 font 'DejaVu Sans,11'
set output 'diagnosis_0_drops.png'
set title 'NeedlePick (25,25) gaussian, dsp mean online: clean samples dropped by episode step'
set xlabel 'step within the episode'
set ylabel 'drop rate of clean samples'
set y2label 'clean samples scored'
set yrange [0:*]
set y2range [0:206193]
set ytics nomirror
set y2tics
set key top right
set grid
set style fill solid 0.25 noborder
set datafile missing 'NaN'
plot 'diagnosis_0_drops.dat' using 1:2 axes x1y2 with boxes lc rgb '#bbbbbb' title 'scored', '' using 1:4 with linespoints lw 2 pt 7 ps 0.6 lc rgb '#d62728' title 'drop rate', 0.043834 with lines dt 2 lc rgb '#444444' title 'overall 0.04'
set terminal pdfcairo size 6in,3.7in font 'DejaVu Sans,9'
set output 'diagnosis_0_drops.pdf'
replot
unset output
