# dspbench report v1 fnv1a64=71395df8e29489a6
set encoding utf8
set terminal pngcairo size 900,560 font 'DejaVu Sans,11'
set output 'profiles_filter_modes.png'
set title 'filter\_modes: performance profiles over 1 shared strata'
set xlabel 'success rate {/Symbol t}'
set ylabel 'fraction of runs with score > {/Symbol t}'
set yrange [0:1.05]
set key top right
set grid
plot 'profiles_filter_modes.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.2 notitle lc 1, '' index 0 using 1:2 with lines lw 2 lc 1 title 'Perturbed (3 runs)', 'profiles_filter_modes.dat' index 1 using 1:3:4 with filledcurves fs transparent solid 0.2 notitle lc 2, '' index 1 using 1:2 with lines lw 2 lc 2 title 'DSP (3 runs)'
set terminal pdfcairo size 6in,3.7in font 'DejaVu Sans,9'
set output 'profiles_filter_modes.pdf'
replot
unset output
