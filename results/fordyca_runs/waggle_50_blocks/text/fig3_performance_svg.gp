# Figure 3 of the paper: P = B / I per condition, mean of runs with 95% intervals.
set terminal svg size 900,520 font ',10'
if (!exists("outfile")) outfile = 'fig3_performance.svg'
set output outfile
set title 'Swarm performance P = B / I per condition (95% CI)'
set ylabel 'P (log scale)'
set logscale y
set yrange [1e-5:1]
set format y '10^{%L}'
set grid ytics
set key off
set boxwidth 0.6
set style fill solid 0.5 border -1
set xtics rotate by -30
plot 'fig3_performance.dat' using 1:3:xtic(2) with boxes lc rgb '#4477aa', \
     '' using 1:3:4:5 with yerrorbars lc rgb 'black' pt 0, \
     '' using 1:($3*1.6):(sprintf('%.2g', $3)) with labels font ',8'
