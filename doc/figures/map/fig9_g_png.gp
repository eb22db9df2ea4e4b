set terminal pngcairo size 1400,1500 font 'DejaVu Sans,10'
set output 'fig9_g.png'
set datafile missing 'NaN'
set multiplot layout 3,2 title 'Fig. 9: normalised metrics at point g over the excitation map'
set xlabel 'dTm/Tm'
set ylabel 'Tm (N m)'
set zlabel 'Q^' rotate
set view 60,40
set hidden3d
set pm3d
unset colorbox
set title 'Q2 relative kinetic energy'
splot 'map_g.dat' using 2:1:3 with lines notitle
set title 'Q3 relative acceleration'
splot 'map_g.dat' using 2:1:4 with lines notitle
set title 'Q4 velocity rise'
splot 'map_g.dat' using 2:1:5 with lines notitle
set title 'Q5 torque rise'
splot 'map_g.dat' using 2:1:6 with lines notitle
set title 'Q6 peak-to-peak acceleration'
splot 'map_g.dat' using 2:1:7 with lines notitle
set title 'Q7 windowed mean square'
splot 'map_g.dat' using 2:1:8 with lines notitle
unset multiplot
