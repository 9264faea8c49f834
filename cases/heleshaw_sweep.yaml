# The paper's fluid-driven fracture study (fracture area and pattern against the inlet
# pressure, one row per cohesion) on the 650-grain pack of heleshaw_sweep_pack.yaml, at equal
# confinement: at one piston force the mean stress Sigma before injection differs between
# cohesions (8.5-11.4 kPa at 0.13 N), and the paper warns that the cohesions then do not
# compare. Each cohesion's preparation is repeated with a corrected piston force until
# Sigma is within 5% of 8 kPa; every inlet pressure (0.4 to 2.5 Sigma) continues from it.
# The UCS labels use the UCS sweep's fit in the paper's form (docs/ucs/results.md).
#
# Run: softsand sweep cases/heleshaw_sweep.yaml   (16 injections, about 1.5 h on 2 cores;
# an interrupted sweep continues with --resume)
name: heleshaw_sweep
case: heleshaw_sweep_pack.yaml
cohesion: {key: stages.1.cohesion, values: [0 Pa, 1e5 Pa, 3e5 Pa, 5e5 Pa]}
inlet_pressure: {key: stages.3.pressures.0.value, values: [3 kPa, 6 kPa, 10 kPa, 20 kPa]}
shared_stages: 3
measure_stage: fix
result_stage: inject
equal_sigma: {target: 8 kPa, force_key: stages.0.walls.0.servo.force, first_force: 0.12 N, tolerance: 0.05}
ucs_fit: {prefactor_mpa: 0.0032, exponent: 3}
