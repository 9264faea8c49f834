# Sweep of the miniature UCS case over cohesion (for ctest): Ch = 0 must give no strength,
# and the strength must grow with Ch.
name: ucs_mini_sweep
case: ucs_mini.yaml
lateral_force: {key: stages.0.walls.0.servo.force, values: [0.4 N]}
cohesion: {key: stages.1.cohesion, values: [0 Pa, 1e5 Pa, 3e5 Pa]}
shared_stages: 1
measure_stage: core
result_stage: compress
