set terminal svg size 1400,1500 font 'DejaVu Sans,10'
set output 'fig9_d.svg'
set datafile missing 'NaN'
set multiplot layout 3,2 title 'Fig. 9: normalised metrics at point d over the excitation map, scene paper'
set xlabel 'dTm/Tm'
set ylabel 'Tm (N m)'
set palette rgbformulae 33,13,10
set cbrange [0:1]
set colorbox
set cblabel 'Q^ (normalised; white: no such point)'
set style fill solid 1.0 noborder
set autoscale fix
set title 'Q2 relative kinetic energy'
plot 'map_d.dat' using 2:1:10:11:12:13:3 with boxxy fc palette notitle, 'map_d.dat' using 2:1 with points pt 7 ps 0.5 lc rgb 'black' notitle
set title 'Q3 relative acceleration'
plot 'map_d.dat' using 2:1:10:11:12:13:4 with boxxy fc palette notitle, 'map_d.dat' using 2:1 with points pt 7 ps 0.5 lc rgb 'black' notitle
set title 'Q4 velocity rise'
plot 'map_d.dat' using 2:1:10:11:12:13:5 with boxxy fc palette notitle, 'map_d.dat' using 2:1 with points pt 7 ps 0.5 lc rgb 'black' notitle
set title 'Q5 torque rise'
plot 'map_d.dat' using 2:1:10:11:12:13:6 with boxxy fc palette notitle, 'map_d.dat' using 2:1 with points pt 7 ps 0.5 lc rgb 'black' notitle
set title 'Q6 peak-to-peak acceleration'
plot 'map_d.dat' using 2:1:10:11:12:13:7 with boxxy fc palette notitle, 'map_d.dat' using 2:1 with points pt 7 ps 0.5 lc rgb 'black' notitle
set title 'Q7 windowed mean square'
plot 'map_d.dat' using 2:1:10:11:12:13:8 with boxxy fc palette notitle, 'map_d.dat' using 2:1 with points pt 7 ps 0.5 lc rgb 'black' notitle
unset multiplot
