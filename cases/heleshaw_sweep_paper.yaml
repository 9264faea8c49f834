# The fracture study at the paper's size (cases/heleshaw_paper.yaml: 5,800 grains, lattice
# 512 x 512 x 8, the paper's 500 x 500 x 8 fracture grid): the corners of the grid of
# cases/heleshaw_sweep.yaml, cohesionless against the strongest cementation, an inlet pressure
# below the confinement and one of 2.5 times it, at equal Sigma (8 kPa, as the small sweep).
# At 1.0 N per piston the Ch = 1e5 Pa pack has Sigma = 6.7 kPa, so the force search starts
# at 1.2 N. Each injection is heleshaw_paper's 0.1 s (17,067 coupled steps).
#
# Run: softsand sweep cases/heleshaw_sweep_paper.yaml --threads 2   (4 injections, about
# 1.8 h on 2 free cores; an interrupted sweep continues with --resume)
name: heleshaw_sweep_paper
case: heleshaw_paper.yaml
cohesion: {key: stages.1.cohesion, values: [0 Pa, 5e5 Pa]}
inlet_pressure: {key: stages.3.pressures.0.value, values: [6 kPa, 20 kPa]}
shared_stages: 3
measure_stage: fix
result_stage: inject
equal_sigma: {target: 6.5 kPa, force_key: stages.0.walls.0.servo.force, first_force: 1.0 N, tolerance: 0.05}
ucs_fit: {prefactor_mpa: 0.0032, exponent: 3}
