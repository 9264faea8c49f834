# The fracture study at the paper's size (cases/heleshaw_paper.yaml: 5,800 grains, lattice
# 512 x 512 x 8, the paper's 500 x 500 x 8 fracture grid): the corners of the grid of
# cases/heleshaw_sweep.yaml, cohesionless against the strongest cementation, an inlet pressure
# below the confinement and one of about 3 times it, at equal Sigma. The target is 6.5 kPa
# (1.0 N per piston gave 6.7 kPa at Ch = 1e5 Pa): at 1.2 N (Sigma = 7.6 kPa without cohesion)
# the one-grain layer buckles, grains ride over each other into the plates, and both the
# Ch = 5e5 Pa compaction (a grain overlapping a neighbour by 40% of its radius) and the
# Ch = 0 injections (a density drift in cells covered by two such grains) were stopped by
# the watchdogs (docs/heleshaw/results.md).
#
# Run: softsand sweep cases/heleshaw_sweep_paper.yaml --threads 2 --set stages.3.until.time=0.06s
# (4 injections of 0.06 s, 10,240 coupled steps each, about 1.2 h on 2 free cores; the fracture
# area of the first run levelled off from 0.045 s; an interrupted sweep continues with --resume)
name: heleshaw_sweep_paper
case: heleshaw_paper.yaml
cohesion: {key: stages.1.cohesion, values: [0 Pa, 5e5 Pa]}
inlet_pressure: {key: stages.3.pressures.0.value, values: [6 kPa, 20 kPa]}
shared_stages: 3
measure_stage: fix
result_stage: inject
equal_sigma: {target: 6.5 kPa, force_key: stages.0.walls.0.servo.force, first_force: 1.0 N, tolerance: 0.05}
ucs_fit: {prefactor_mpa: 0.0032, exponent: 3}
