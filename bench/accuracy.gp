# accuracy.gp - plots bench_accuracy's CSV: AO RMSE against bake seconds (log-log), one line per
# sampler and one panel per fixture, with the adaptive runs as points; and the same against rays
# per texel (the noise-free axis: seconds on a shared machine wobble).
# usage: gnuplot -e "csv='bench-results/accuracy.csv'; out='bench-results'" bench/accuracy.gp
if (!exists("csv")) csv = 'bench-results/accuracy.csv'
if (!exists("out")) out = 'bench-results'
set datafile separator ","
set terminal pngcairo size 1400,1000 font ",11" noenhanced
set logscale xy
set grid
set key bottom left
# Columns: 1 fixture, 2 role, 3 sampler, 12 rays_per_texel, 13 seconds, 15 rmse.
sel(fx, role, s, col) = (strcol(1) eq fx && strcol(2) eq role && strcol(3) eq s) ? column(col) : NaN
fixtures = "well trench wall sculpt"
do for [axis in "seconds rays"] {
    set output sprintf("%s/accuracy_%s.png", out, axis)
    xcol = axis eq "seconds" ? 13 : 12
    set multiplot layout 2,2 title sprintf("maskbake AO: RMSE against %s (bench_accuracy)", axis eq "seconds" ? "bake seconds" : "rays per texel")
    do for [fx in fixtures] {
        set title fx
        set xlabel (axis eq "seconds" ? "bake seconds (2 threads)" : "AO rays per texel")
        set ylabel "RMSE"
        plot csv using (sel(fx, "sweep", "random", xcol)):(sel(fx, "sweep", "random", 15)) with linespoints lw 2 pt 7 title "random", \
             csv using (sel(fx, "sweep", "stratified", xcol)):(sel(fx, "sweep", "stratified", 15)) with linespoints lw 2 pt 5 title "stratified", \
             csv using (sel(fx, "sweep", "sobol", xcol)):(sel(fx, "sweep", "sobol", 15)) with linespoints lw 2 pt 9 title "sobol", \
             csv using (sel(fx, "adaptive", "sobol", xcol)):(sel(fx, "adaptive", "sobol", 15)) with points pt 13 ps 2 title "sobol adaptive (--ao-error)"
    }
    unset multiplot
}
