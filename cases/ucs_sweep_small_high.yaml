# Subset of cases/ucs_sweep_small.yaml at the highest lateral force (the paper's 333 N, 28 N
# here, ~65 kPa on the pistons), where the miniature used to stop: Ch = 3e5, 5e5, 1e5 Pa in that
# order (the weakest sample, which flows in stage (b), last). One shared compaction.
# About 16 min per point at --threads 1 with the automatic step, 8-14 min with the adaptive one
# (ucs_small's default; more for a sample that flows). Results:
# docs/ucs/results.md.
# Run: nice -n 10 softsand sweep cases/ucs_sweep_small_high.yaml --threads 1
name: ucs_sweep_small_high
case: ucs_small.yaml
lateral_force: {key: stages.0.walls.0.servo.force, values: [28 N]}
cohesion: {key: stages.1.cohesion, values: [3e5 Pa, 5e5 Pa, 1e5 Pa]}
shared_stages: 1
measure_stage: core
result_stage: compress
