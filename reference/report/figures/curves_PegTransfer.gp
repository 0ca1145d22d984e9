# dspbench report v1 fnv1a64=3f5cd7612686d774
set encoding utf8
set terminal pngcairo size 900,560 font 'DejaVu Sans,11'
set output 'curves_PegTransfer.png'
set title 'PegTransfer: success along training'
set xlabel 'training step'
set ylabel 'success rate'
set yrange [0:1.05]
set key outside right
set grid
plot 'curves_PegTransfer.dat' index 0 using 1:2:3:4 with yerrorlines lw 2 title '(25,25) gaussian dsp', 'curves_PegTransfer.dat' index 1 using 1:2:3:4 with yerrorlines lw 2 title '100 clean bc (not flat)', 'curves_PegTransfer.dat' index 2 using 1:2:3:4 with yerrorlines lw 2 title '100 clean dsp', 'curves_PegTransfer.dat' index 3 using 1:2:3:4 with yerrorlines lw 2 title '(25,25) gaussian dp'
set terminal pdfcairo size 6in,3.7in font 'DejaVu Sans,9'
set output 'curves_PegTransfer.pdf'
replot
unset output
