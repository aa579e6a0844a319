# B, I and P against loss, mean with 95% bands, one line per group.
set terminal pngcairo size 1200,420 font ',9'
if (!exists("outfile")) outfile = 'summary.png'
set output outfile
set multiplot layout 1,3
set grid
set xlabel 'loss'
set key top right font ',8'
set title 'blocks B'
plot 'plot.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc 1 notitle, '' index 0 using 1:2 with linespoints lw 2 pt 7 ps 0.5 lc 1 title 'base=../set1.ini reading=spec', \
     'plot.dat' index 1 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc 2 notitle, '' index 1 using 1:2 with linespoints lw 2 pt 7 ps 0.5 lc 2 title 'base=../set6.ini reading=spec', \
     'plot.dat' index 2 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc 3 notitle, '' index 2 using 1:2 with linespoints lw 2 pt 7 ps 0.5 lc 3 title 'base=../set9.ini reading=spec', \
     'plot.dat' index 3 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc 4 notitle, '' index 3 using 1:2 with linespoints lw 2 pt 7 ps 0.5 lc 4 title 'base=../rcs.ini reading=spec', \
     'plot.dat' index 4 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc 5 notitle, '' index 4 using 1:2 with linespoints lw 2 pt 7 ps 0.5 lc 5 title 'base=../silent.ini reading=spec'
set title 'inaccuracies I'
plot 'plot.dat' index 0 using 1:6:7 with filledcurves fs transparent solid 0.15 noborder lc 1 notitle, '' index 0 using 1:5 with linespoints lw 2 pt 7 ps 0.5 lc 1 title 'base=../set1.ini reading=spec', \
     'plot.dat' index 1 using 1:6:7 with filledcurves fs transparent solid 0.15 noborder lc 2 notitle, '' index 1 using 1:5 with linespoints lw 2 pt 7 ps 0.5 lc 2 title 'base=../set6.ini reading=spec', \
     'plot.dat' index 2 using 1:6:7 with filledcurves fs transparent solid 0.15 noborder lc 3 notitle, '' index 2 using 1:5 with linespoints lw 2 pt 7 ps 0.5 lc 3 title 'base=../set9.ini reading=spec', \
     'plot.dat' index 3 using 1:6:7 with filledcurves fs transparent solid 0.15 noborder lc 4 notitle, '' index 3 using 1:5 with linespoints lw 2 pt 7 ps 0.5 lc 4 title 'base=../rcs.ini reading=spec', \
     'plot.dat' index 4 using 1:6:7 with filledcurves fs transparent solid 0.15 noborder lc 5 notitle, '' index 4 using 1:5 with linespoints lw 2 pt 7 ps 0.5 lc 5 title 'base=../silent.ini reading=spec'
set title 'P = B / I'
plot 'plot.dat' index 0 using 1:9:10 with filledcurves fs transparent solid 0.15 noborder lc 1 notitle, '' index 0 using 1:8 with linespoints lw 2 pt 7 ps 0.5 lc 1 title 'base=../set1.ini reading=spec', \
     'plot.dat' index 1 using 1:9:10 with filledcurves fs transparent solid 0.15 noborder lc 2 notitle, '' index 1 using 1:8 with linespoints lw 2 pt 7 ps 0.5 lc 2 title 'base=../set6.ini reading=spec', \
     'plot.dat' index 2 using 1:9:10 with filledcurves fs transparent solid 0.15 noborder lc 3 notitle, '' index 2 using 1:8 with linespoints lw 2 pt 7 ps 0.5 lc 3 title 'base=../set9.ini reading=spec', \
     'plot.dat' index 3 using 1:9:10 with filledcurves fs transparent solid 0.15 noborder lc 4 notitle, '' index 3 using 1:8 with linespoints lw 2 pt 7 ps 0.5 lc 4 title 'base=../rcs.ini reading=spec', \
     'plot.dat' index 4 using 1:9:10 with filledcurves fs transparent solid 0.15 noborder lc 5 notitle, '' index 4 using 1:8 with linespoints lw 2 pt 7 ps 0.5 lc 5 title 'base=../silent.ini reading=spec'
unset multiplot
