# The fracture sweep in miniature for ctest (tests/apps/test_sweep_heleshaw.cpp): the
# 300-grain heleshaw_mini pack, one cohesion, a low and a high inlet pressure.
name: heleshaw_mini_sweep
case: heleshaw_mini.yaml
cohesion: {key: stages.1.cohesion, values: [1e5 Pa]}
inlet_pressure: {key: stages.3.pressures.0.value, values: [1 kPa, 10 kPa]}
shared_stages: 3
measure_stage: fix
result_stage: inject
