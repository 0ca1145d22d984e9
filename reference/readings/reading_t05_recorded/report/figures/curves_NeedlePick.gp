# dspbench report v1 fnv1a64=266cf1f429f9a92d
set encoding utf8
set terminal pngcairo size 900,560 font 'DejaVu Sans,11'
set output 'curves_NeedlePick.png'
set title 'NeedlePick: success along training'
set xlabel 'training step'
set ylabel 'success rate'
set yrange [0:1.05]
set key outside right
set grid
plot 'curves_NeedlePick.dat' index 0 using 1:2:3:4 with yerrorlines lw 2 title '(25,25) gaussian dsp', 'curves_NeedlePick.dat' index 1 using 1:2:3:4 with yerrorlines lw 2 title '(25,25) gaussian dp'
set terminal pdfcairo size 6in,3.7in font 'DejaVu Sans,9'
set output 'curves_NeedlePick.pdf'
replot
unset output
