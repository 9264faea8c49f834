# The paper's fluid-driven fracture test (Section 5) at its size: an octagonal Hele-Shaw
# cell of ~4.8 cm inradius after compaction, gap h = 1.5 mm, central inlet of radius
# 3.5 mm, the paper's (500, 500, 8) fracture grid over the cell (0.192 x 0.192 x 0.1875 mm
# cells) and a 512 x 512 x 8 lattice of 0.1875 mm (1/6.1 of the mean grain diameter).
#
# Grains: truncated normal, mean 1.15 mm, sd 0.15 mm, in [0.9, 1.4] mm (one layer in the
# 1.5 mm gap). The paper's N = 1e4 grains do not fit: 1e4 grains of 1.15 mm would cover
# 1.4 times the cell's area in one layer; 5,800 fill it at an area fraction of ~0.8 after
# compaction (the paper's numbers fit together only for ~0.86 mm grains and a 1/6 spacing of
# 0.14 mm, i.e. a 670 x 670 x 11 grid). Lateral force 1.0 N per piston: 0.4 N gave a mean
# stress Sigma of only 2.6 kPa before injection (the force spreads over a cell twice the size
# of heleshaw_small's), 1.0 N puts Sigma in the range of the small cases (6-11 kPa).
#
# The fluid: as in heleshaw_small.yaml (0.2 Pa s instead of 0.1 cP, tau = 0.6; see there).
# Not run in CI; `softsand check cases/heleshaw_paper.yaml` prints its run time and memory.
#
# Run: softsand run cases/heleshaw_paper.yaml   (check first: softsand check ...)
name: heleshaw_paper
seed: 13
materials:
  - {density: 2650 kg/m^3, young: 1e7 Pa, poisson: 0.15, friction: 0.7, restitution: 0.055}
domain: {lo: [-70 mm, -70 mm, -0.5 mm], hi: [70 mm, 70 mm, 2 mm], periodic: {x: false, y: false, z: false}}
particles:
  insert:
    count: 5800
    region: {octagon: {inradius: 64 mm, from: 0 mm, to: 1.5 mm}}
    exclude: {cylinder: {radius: 3.6 mm, from: -1 mm, to: 3 mm}}
    diameter: {distribution: truncated_normal, mean: 1.15 mm, sd: 0.15 mm, min: 0.9 mm, max: 1.4 mm}
walls:
  - {name: bottom, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
  - {name: top, plane: {point: [0, 0, 1.5 mm], normal: [0, 0, -1]}}
  - {name: pistons, fluid_transparent: true, octagon: {inradius: 64.2 mm, from: 0, to: 1.5 mm}}
  - {name: inlet_screen, fluid_transparent: true, cylinder: {radius: 3.5 mm, grains_inside: false, from: 0, to: 1.5 mm}}
time: {mode: auto}
fluid:
  density: 1000 kg/m^3
  viscosity: 0.2 Pa s
  lattice: {spacing: 0.1875 mm, lo: [-48 mm, -48 mm, 0 mm], hi: [48 mm, 48 mm, 1.5 mm]}
  collision: trt
  tau: 0.6
  boundaries:
    - {name: plates, no_slip: {}, faces: [z_min, z_max]}
    - {name: outlet, pressure: {value: 0 Pa}, faces: [x_min, x_max, y_min, y_max], behind_walls: [pistons]}
    - {name: inlet, pressure: {value: 0 Pa}, inside: {cylinder: {radius: 3.5 mm, from: -1 mm, to: 3 mm}}}
  fracture: {cells: [500, 500, 8], slice: 4, lo: [-48 mm, -48 mm, 0 mm], hi: [48 mm, 48 mm, 1.5 mm]}
stages:
  - name: compact
    cohesion: 0 Pa
    walls:
      - {wall: pistons, servo: {force: 1.0 N, max_speed: 0.1 m/s}}
    until: {static: {kinetic_energy_per_grain: 1e-11 J}, max_time: 3 s}
  - name: cement
    cohesion: 1e5 Pa
    until: {static: {kinetic_energy_per_grain: 1e-11 J}, max_time: 2 s}
  - name: fix
    walls:
      - {wall: pistons, fixed: true}
    until: {time: 0.01 s}
  - name: inject
    fluid: true
    pressures:
      - {boundary: inlet, value: 5 kPa, ramp_time: 0.005 s}
    vtk_every: 0.01 s
    until: {time: 0.1 s}
