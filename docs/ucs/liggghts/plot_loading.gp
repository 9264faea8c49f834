# The stress-strain curves of the loading of ucs_small in softsand and LIGGGHTS on one plot
# (README.md here: the runs and their folders).
# Run: gnuplot -e "lig='L.txt'; ligs='LS.txt'; ssf='F.csv'; ssb='B.csv'; ssa='A.csv'; ssd='D.csv'; out='ucs_small_loading.png'" plot_loading.gp
#   lig, ligs: the `out` files of ucs_small_loading.in at dt = 3.87e-6 s and 1.845e-6 s
#   (space separated: time_s strain axial_stress_pa top_force_n bottom_force_n);
#   ssf, ssb, ssd: stress_strain.csv of ucs_small_loading.yaml (no contact history) at the fixed
#   3.87e-6 s, the automatic step and the adaptive step; ssa: stress_strain.csv of the restart
#   from the checkpoint (with contact history). The axial stress is the top plate's force over
#   pi (11 mm)^2 (column 4 of stress_strain.csv: a case without a cut has no stress area).
set terminal pngcairo size 1000,650 font ",11"
set output out
set title "ucs\\_small loading from the same grains: softsand and LIGGGHTS 3.8 (Ch = 3e5 Pa, 2.5 mm/s)"
set xlabel "axial strain (%)"
set ylabel "axial stress (Pa)"
set key bottom right
set grid
set xrange [0:6]
set datafile separator ","
A = pi * 0.011**2
plot "< tr ' ' ',' < ".lig using ($2*100):3 every ::1 with lines lw 2 lc rgb "#d62728" title "LIGGGHTS, dt = 0.1 t_R (no history)", \
     "< tr ' ' ',' < ".ligs using ($2*100):3 every ::1 with lines lw 1 lc rgb "#ff9896" title "LIGGGHTS, dt = 0.048 t_R (no history), to 2.5%", \
     ssf using ($2*100):($4/A) with lines lw 2 dt 2 lc rgb "#1f77b4" title "softsand, dt = 0.1 t_R (no history)", \
     ssb using ($2*100):($4/A) with lines lw 1 lc rgb "#17becf" title "softsand, automatic dt = 0.048 t_R (no history)", \
     ssd using ($2*100):($4/A) with lines lw 1 lc rgb "#9467bd" title "softsand, adaptive dt (no history)", \
     ssa using ($2*100):($4/A) with lines lw 2 lc rgb "#2ca02c" title "softsand restart with contact history, automatic dt"
