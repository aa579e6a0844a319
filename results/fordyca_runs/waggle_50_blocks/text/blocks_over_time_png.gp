# Blocks collected over time per condition: mean with a 95% band.
set terminal pngcairo size 900,520 font ',10'
if (!exists("outfile")) outfile = 'blocks_over_time.png'
set output outfile
set title 'Blocks collected over time (mean of runs, 95% band)'
set xlabel 'tick'
set ylabel 'cumulative blocks'
set grid
set key left top
plot 'blocks_over_time.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#332288' notitle, \
     '' index 0 using 1:2 with lines lw 2 dt 1 lc rgb '#332288' title 'set9', \
     'blocks_over_time.dat' index 1 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#88ccee' notitle, \
     '' index 1 using 1:2 with lines lw 2 dt 1 lc rgb '#88ccee' title 'rcs', \
     'blocks_over_time.dat' index 2 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#44aa99' notitle, \
     '' index 2 using 1:2 with lines lw 2 dt 1 lc rgb '#44aa99' title 'crw'
