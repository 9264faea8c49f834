# Subset of cases/ucs_sweep_small.yaml (about 100 minutes on one thread with the automatic step,
# about 25 with the adaptive one, ucs_small's default): the middle
# lateral force (the paper's 166 N, 14 N here, as in ucs_small) and Ch = 3e5, 5e5, 1e5 Pa (in
# that order, so that the weakest sample, which may flow in stage (b), comes last). One shared
# compaction. Results: docs/ucs/results.md.
# Run: nice -n 10 softsand sweep cases/ucs_sweep_small_mid.yaml --threads 1
name: ucs_sweep_small_mid
case: ucs_small.yaml
lateral_force: {key: stages.0.walls.0.servo.force, values: [14 N]}
cohesion: {key: stages.1.cohesion, values: [3e5 Pa, 5e5 Pa, 1e5 Pa]}
shared_stages: 1
measure_stage: core
result_stage: compress
