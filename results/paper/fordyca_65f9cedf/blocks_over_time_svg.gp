# Blocks collected over time per condition: mean with a 95% band.
set terminal svg size 900,520 font ',10'
if (!exists("outfile")) outfile = 'blocks_over_time.svg'
set output outfile
set title 'Blocks collected over time (mean of runs, 95% band)'
set xlabel 'tick'
set ylabel 'cumulative blocks'
set grid
set key left top
plot 'blocks_over_time.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#332288' notitle, \
     '' index 0 using 1:2 with lines lw 2 dt 1 lc rgb '#332288' title 'set1', \
     'blocks_over_time.dat' index 1 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#88ccee' notitle, \
     '' index 1 using 1:2 with lines lw 2 dt 1 lc rgb '#88ccee' title 'set2', \
     'blocks_over_time.dat' index 2 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#44aa99' notitle, \
     '' index 2 using 1:2 with lines lw 2 dt 1 lc rgb '#44aa99' title 'set3', \
     'blocks_over_time.dat' index 3 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#117733' notitle, \
     '' index 3 using 1:2 with lines lw 2 dt 2 lc rgb '#117733' title 'set4', \
     'blocks_over_time.dat' index 4 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#999933' notitle, \
     '' index 4 using 1:2 with lines lw 2 dt 2 lc rgb '#999933' title 'set5', \
     'blocks_over_time.dat' index 5 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ddcc77' notitle, \
     '' index 5 using 1:2 with lines lw 2 dt 2 lc rgb '#ddcc77' title 'set6', \
     'blocks_over_time.dat' index 6 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#cc6677' notitle, \
     '' index 6 using 1:2 with lines lw 2 dt 3 lc rgb '#cc6677' title 'set7', \
     'blocks_over_time.dat' index 7 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#882255' notitle, \
     '' index 7 using 1:2 with lines lw 2 dt 3 lc rgb '#882255' title 'set8', \
     'blocks_over_time.dat' index 8 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#aa4499' notitle, \
     '' index 8 using 1:2 with lines lw 2 dt 3 lc rgb '#aa4499' title 'set9', \
     'blocks_over_time.dat' index 9 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#4477aa' notitle, \
     '' index 9 using 1:2 with lines lw 2 dt 1 lc rgb '#4477aa' title 'rcs', \
     'blocks_over_time.dat' index 10 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ee6677' notitle, \
     '' index 10 using 1:2 with lines lw 2 dt 1 lc rgb '#ee6677' title 'crw', \
     'blocks_over_time.dat' index 11 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#228833' notitle, \
     '' index 11 using 1:2 with lines lw 2 dt 1 lc rgb '#228833' title 'silent'
