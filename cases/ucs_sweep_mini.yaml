# The paper's strength study (UCS against Ch and Ch*Phi_c) on the miniature sample
# (tests/cases/ucs_mini.yaml, ~250 grains in the core): the paper's cohesions, and its
# lateral forces 33, 166, 333 N scaled by the piston area (paper ~5.1e-3 m^2, here
# ~4.1e-5 m^2) to 0.27, 1.33, 2.67 N. Minutes on 2 cores; a first look, not converged in
# sample size. Run: softsand sweep cases/ucs_sweep_mini.yaml
name: ucs_sweep_mini
case: ../tests/cases/ucs_mini.yaml
lateral_force: {key: stages.0.walls.0.servo.force, values: [0.27 N, 1.33 N, 2.67 N]}
cohesion: {key: stages.1.cohesion, values: [1e5 Pa, 2e5 Pa, 3e5 Pa, 4e5 Pa, 5e5 Pa]}
shared_stages: 1
measure_stage: core
result_stage: compress
