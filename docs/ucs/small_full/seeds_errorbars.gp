# The ucs_small sweep (sweep.csv) with the seed scatter of two of its points (seeds.csv) as
# error bars (mean +- one sample sd of three seeds, in Ch Phi_c and in UCS), the sweep's fit
# (sweep.json paper_form) and the paper's line. Run here: gnuplot seeds_errorbars.gp
set terminal pngcairo size 900,640 font ",11"
set output "ucs_vs_ch_phic_seeds.png"
set datafile separator ","
set logscale xy
set xlabel "Ch Phi_c (MPa)"
set ylabel "UCS (MPa)"
set key top left box opaque
set grid
set cblabel "F_{lat} (N)"
set format y "10^{%T}"
set title noenhanced "ucs_small: 15 sweep points, seed scatter at two of them (3 seeds each)"
k = 0.0022798843974119157; n = 3.4939453185930947
# mean and sd of column c over the rows of one cohesion (seeds.csv)
sel(ch) = (column(2) == ch ? 1 : NaN)
stats "seeds.csv" using ($2*$4/1e6*sel(3e5)):($5/1e6*sel(3e5)) nooutput prefix "A"
stats "seeds.csv" using ($2*$4/1e6*sel(5e5)):($5/1e6*sel(5e5)) nooutput prefix "B"
set print $means
print sprintf("%g,%g,%g,%g", A_mean_x, A_mean_y, A_stddev_x*sqrt(3./2), A_stddev_y*sqrt(3./2))
print sprintf("%g,%g,%g,%g", B_mean_x, B_mean_y, B_stddev_x*sqrt(3./2), B_stddev_y*sqrt(3./2))
unset print
set xrange [0.15:3]
set yrange [5e-6:0.1]
plot "sweep.csv" using ($2*$5/1e6):($7/1e6):1 with points pt 7 ps 1.2 lc palette notitle, \
     $means using 1:2:3:4 with xyerrorbars pt 1 ps 2.5 lw 1.5 lc rgb "black" title "3 seeds: mean +- sd (5e5 Pa: stress at 6%)", \
     k*x**n lw 2 lc rgb "#1f77b4" title sprintf("fit: UCS = %.5f (Ch Phi_c)^{%.2f}", k, n), \
     0.01*x**3 lw 2 dt 2 lc rgb "#d62728" title "paper: UCS = 0.01 (Ch Phi_c)^3"
