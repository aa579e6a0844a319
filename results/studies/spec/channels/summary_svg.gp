# B, I and P for each channel.spec, mean with 95% intervals, one bar per group.
set terminal svg size 1100,1350 font ',9'
if (!exists("outfile")) outfile = 'summary.svg'
set output outfile
set datafile separator '\t'
set multiplot layout 3,1
set grid ytics
set lmargin 14
set xtics rotate by 20 right font ',8' nomirror
set xrange [-0.6:4.6]
set yrange [0:*]
set style fill solid 0.45 noborder
set offsets 0, 0, graph 0.22, 0
set xlabel 'channel.spec'
set key inside top center horizontal opaque box font ',8'
set title 'blocks B'
plot 'plot.dat' index 0 using ($1 + -0.2):3:4:5:(0.36000000000000004):xtic(2) with boxerrorbars lc 1 title 'base=../set9.ini reading=spec', \
     'plot.dat' index 1 using ($1 + 0.2):3:4:5:(0.36000000000000004) with boxerrorbars lc 2 title 'base=../rcs.ini reading=spec'
set title 'inaccuracies I'
plot 'plot.dat' index 0 using ($1 + -0.2):6:7:8:(0.36000000000000004):xtic(2) with boxerrorbars lc 1 title 'base=../set9.ini reading=spec', \
     'plot.dat' index 1 using ($1 + 0.2):6:7:8:(0.36000000000000004) with boxerrorbars lc 2 title 'base=../rcs.ini reading=spec'
set title 'P = B / I'
plot 'plot.dat' index 0 using ($1 + -0.2):9:10:11:(0.36000000000000004):xtic(2) with boxerrorbars lc 1 title 'base=../set9.ini reading=spec', \
     'plot.dat' index 1 using ($1 + 0.2):9:10:11:(0.36000000000000004) with boxerrorbars lc 2 title 'base=../rcs.ini reading=spec'
unset multiplot
