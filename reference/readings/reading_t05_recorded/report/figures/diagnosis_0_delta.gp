# dspbench report v1 fnv1a64=9cc111eff9964fc8
set encoding utf8
set terminal pngcairo size 900,560 font 'DejaVu Sans,11'
set output 'diagnosis_0_delta.png'
set title 'NeedlePick (25,25) gaussian, dsp mean online: log10 δ in the last window'
set xlabel 'log10 δ (end bins: below −5, 1 and above)'
set ylabel 'fraction of the set'
set xrange [-5.5:1.5]
set yrange [0:*]
set key top left
set grid
set datafile missing 'NaN'
set arrow from -1.3003, graph 0 to -1.3003, graph 1 nohead dt 2 lw 2 lc rgb '#444444'
set label 'mean γ 0.0501' at -1.3003, graph 0.95 left offset 0.5,0
plot 'diagnosis_0_delta.dat' using 1:2 with histeps lw 2 lc rgb '#1f77b4' title 'D (clean set) (192414)', '' using 1:3 with histeps lw 2 lc rgb '#2ca02c' title 'D̃, clean samples (154299)', '' using 1:4 with histeps lw 2 lc rgb '#d62728' title 'D̃, perturbed samples (37287)'
set terminal pdfcairo size 6in,3.7in font 'DejaVu Sans,9'
set output 'diagnosis_0_delta.pdf'
replot
unset output
