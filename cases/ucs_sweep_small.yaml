# The paper's strength study (UCS against Ch and Ch*Phi_c) at ucs_small size (cases/ucs_small.yaml,
# ~6,000 grains in the core): the paper's cohesions and its lateral forces 33, 166, 333 N scaled
# by the piston area as in ucs_small (166 N -> 14 N) to 2.8, 14, 28 N. One compaction per
# F_lat is shared by its five cementations (shared_stages: 1).
# Run time with the adaptive step (ucs_small's default; measured at --threads 1, two workers on
# 2 cores): 3-14 min of CPU per point (181-844 s; the weak packs that flow in (b) take longest),
# 0.5-2.5 min per compaction, about 2.0 core-hours for all 15 points (docs/ucs/results.md, "all 15
# points"). With `--set time.mode=auto` it was 4-5 h.
# A subset: cases/ucs_sweep_small_mid.yaml (F_lat = 14 N).
# Run: softsand sweep cases/ucs_sweep_small.yaml [--threads N]
name: ucs_sweep_small
case: ucs_small.yaml
lateral_force: {key: stages.0.walls.0.servo.force, values: [2.8 N, 14 N, 28 N]}
cohesion: {key: stages.1.cohesion, values: [1e5 Pa, 2e5 Pa, 3e5 Pa, 4e5 Pa, 5e5 Pa]}
shared_stages: 1
measure_stage: core
result_stage: compress
