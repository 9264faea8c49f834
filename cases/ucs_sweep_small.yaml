# The paper's strength study (UCS against Ch and Ch*Phi_c) at ucs_small size (cases/ucs_small.yaml,
# ~6,000 grains in the core): the paper's cohesions and its lateral forces 33, 166, 333 N scaled
# by the piston area as in ucs_small (166 N -> 14 N) to 2.8, 14, 28 N. One compaction per
# F_lat is shared by its five cementations (shared_stages: 1).
# Run time (measured at --threads 1 on 2 cores shared with another job): 16-18 min per point
# (the compression at the paper's 2.5 mm/s to 6% strain, 0.96 s of simulated time, is most
# of it), 27 min for a sample that flows in (b), plus ~3 min per compaction, so the full 15
# points take about 4-5 h.
# A subset that fits ~100 minutes: cases/ucs_sweep_small_mid.yaml (F_lat = 14 N). Results of
# the runs made so far: docs/ucs/results.md.
# Run: softsand sweep cases/ucs_sweep_small.yaml [--threads N]
name: ucs_sweep_small
case: ucs_small.yaml
lateral_force: {key: stages.0.walls.0.servo.force, values: [2.8 N, 14 N, 28 N]}
cohesion: {key: stages.1.cohesion, values: [1e5 Pa, 2e5 Pa, 3e5 Pa, 4e5 Pa, 5e5 Pa]}
shared_stages: 1
measure_stage: core
result_stage: compress
