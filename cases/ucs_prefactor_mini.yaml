# What sets the prefactor of UCS = k (Ch Phi_c)^n (docs/ucs/results.md, "The prefactor"):
# the miniature sample (tests/cases/ucs_mini.yaml) at the paper's middle lateral force
# scaled to 1.33 N, over the paper's five cohesions. The study runs it several times with
# one key changed for every run of the sweep, e.g. the loading speed (10 mm/s in the case):
#   softsand sweep cases/ucs_prefactor_mini.yaml --out runs/prefactor_v2.5 \
#       --set "stages.4.walls.0.velocity=[0, 0, -2.5 mm/s]"
# or the cementation load F_v (0.4 N in the case): --set stages.1.walls.0.servo.force=0.8N
name: ucs_prefactor_mini
case: ../tests/cases/ucs_mini.yaml
lateral_force: {key: stages.0.walls.0.servo.force, values: [1.33 N]}
cohesion: {key: stages.1.cohesion, values: [1e5 Pa, 2e5 Pa, 3e5 Pa, 4e5 Pa, 5e5 Pa]}
shared_stages: 1
measure_stage: core
result_stage: compress
