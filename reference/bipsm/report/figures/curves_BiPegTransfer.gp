# dspbench report v1 fnv1a64=3974a2c5d0e543f5
set encoding utf8
set terminal pngcairo size 900,560 font 'DejaVu Sans,11'
set output 'curves_BiPegTransfer.png'
set title 'BiPegTransfer: success along training'
set xlabel 'training step'
set ylabel 'success rate'
set yrange [0:1.05]
set key outside right
set grid
plot 'curves_BiPegTransfer.dat' index 0 using 1:2:3:4 with yerrorlines lw 2 title '(25,25) gaussian dp', 'curves_BiPegTransfer.dat' index 1 using 1:2:3:4 with yerrorlines lw 2 title '(25,25) gaussian oracle', 'curves_BiPegTransfer.dat' index 2 using 1:2:3:4 with yerrorlines lw 2 title '(25,25) gaussian dsp (not flat)', 'curves_BiPegTransfer.dat' index 3 using 1:2:3:4 with yerrorlines lw 2 title '100 clean bc (not flat)', 'curves_BiPegTransfer.dat' index 4 using 1:2:3:4 with yerrorlines lw 2 title '(25,25) gaussian clean\_only', 'curves_BiPegTransfer.dat' index 5 using 1:2:3:4 with yerrorlines lw 2 title '100 clean dsp'
set terminal pdfcairo size 6in,3.7in font 'DejaVu Sans,9'
set output 'curves_BiPegTransfer.pdf'
replot
unset output
