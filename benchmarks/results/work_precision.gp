# Work-precision chart from work_precision.csv (written by build/benchmarks/clunk_work_precision).
# Render: cd benchmarks/results && gnuplot work_precision.gp   (writes ../../doc/figures/work_precision.{png,svg})
set datafile separator ','
set logscale xy
set format y '10^{%T}'
set format x '10^{%T}'
set key bottom left font ',9'
set grid
sel(w, m, h) = (strcol(1) eq w && strcol(2) eq m && (h < 0 || abs($4 - h) < 1e-12)) ? 1 : 0
ex(w, c) = (strcol(1) eq w && strcol(2) eq 'exact') ? column(c) : 1/0
do for [fmt in 'png svg'] {
  if (fmt eq 'png') { set terminal pngcairo size 1400,1000 font 'DejaVu Sans,10' } else { set terminal svg size 1400,1000 font 'DejaVu Sans,10' }
  set output '../../doc/figures/work_precision.'.fmt
  set multiplot layout 2,2 title 'CPU time against error, exact solver and GSL BDF (msbdf), same run, same machine'
  do for [w in 'M59 map'] {
    do for [c in '6 7'] {
      set title (w eq 'M59' ? 'single case M(5,9)' : 'the 45-case map (max over cases)').' - '.(c eq '6' ? 'first primary impact time error (s)' : 'theta3 peak relative error')
      set xlabel 'CPU time (s)'
      set ylabel (c eq '6' ? 'error (s)' : 'relative error')
      plot 'work_precision.csv' every ::1 using (ex(w, 5)):(ex(w, c+0)) with points pt 7 ps 2 lc rgb 'black' title 'exact (at its 1e-13 s event tolerance)', \
        '' using (sel(w, 'bdf-step-over', 1e-3) ? $5 : 1/0):(column(c+0)) with linespoints pt 4 lc rgb '#d62728' title 'BDF step-over, hmax 1e-3', \
        '' using (sel(w, 'bdf-step-over', 4e-5) ? $5 : 1/0):(column(c+0)) with linespoints pt 5 lc rgb '#ff7f0e' title 'BDF step-over, hmax 4e-5 (paper)', \
        '' using (sel(w, 'bdf-step-over', 1e-5) ? $5 : 1/0):(column(c+0)) with linespoints pt 6 lc rgb '#bcbd22' title 'BDF step-over, hmax 1e-5', \
        '' using (sel(w, 'bdf-located', 1e-3) ? $5 : 1/0):(column(c+0)) with linespoints pt 8 lc rgb '#1f77b4' title 'BDF located, hmax 1e-3', \
        '' using (sel(w, 'bdf-located', 4e-5) ? $5 : 1/0):(column(c+0)) with linespoints pt 9 lc rgb '#17becf' title 'BDF located, hmax 4e-5', \
        '' using (sel(w, 'bdf-located', 1e-5) ? $5 : 1/0):(column(c+0)) with linespoints pt 10 lc rgb '#2ca02c' title 'BDF located, hmax 1e-5'
    }
  }
  unset multiplot
}
