# dspbench report v1 fnv1a64=134411c17431f0d9
set encoding utf8
set terminal pngcairo size 900,560 font 'DejaVu Sans,11'
set output 'thresholds_NeedlePick.png'
set title 'NeedlePick: thresholds (strict\_var = mu - sigma\^2), (25,25), online'
set ylabel 'success rate (IQM, 95% CI)'
set yrange [0:1.05]
set style data histogram
set style histogram errorbars gap 2 lw 1
set style fill solid 0.6 border -1
set key top right
set grid ytics
set datafile missing 'NaN'
plot 'thresholds_NeedlePick.dat' using 3:4:5:xtic(2) title 'Gaussian'
set terminal pdfcairo size 6in,3.7in font 'DejaVu Sans,9'
set output 'thresholds_NeedlePick.pdf'
replot
unset output
