# Miniature of the paper's fluid-injection test (Section 5) for ctest: ~300 grains in a
# Hele-Shaw cell (gap 1.5 mm) of ~1 cm radius, a coarse lattice (4 cells across the gap,
# 3 per grain diameter). Preparation as in the UCS protocol, then constant-pressure
# injection at the central inlet with the outer perimeter open (p = 0).
name: heleshaw_mini
seed: 5
materials:
  - {density: 2650 kg/m^3, young: 1e7 Pa, poisson: 0.15, friction: 0.7, restitution: 0.055}
domain: {lo: [-16 mm, -16 mm, -0.5 mm], hi: [16 mm, 16 mm, 2 mm], periodic: {x: false, y: false, z: false}}
particles:
  insert:
    count: 300
    region: {octagon: {inradius: 14 mm, from: 0 mm, to: 1.5 mm}}
    exclude: {cylinder: {radius: 3.6 mm, from: -1 mm, to: 3 mm}}
    diameter: {distribution: truncated_normal, mean: 1.15 mm, sd: 0.15 mm, min: 0.9 mm, max: 1.4 mm}
walls:
  - {name: bottom, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
  - {name: top, plane: {point: [0, 0, 1.5 mm], normal: [0, 0, -1]}}
  - {name: pistons, fluid_transparent: true, octagon: {inradius: 14.2 mm, from: 0, to: 1.5 mm}}
  - {name: inlet_screen, fluid_transparent: true, cylinder: {radius: 3.5 mm, grains_inside: false, from: 0, to: 1.5 mm}}
time: {mode: auto}
fluid:
  density: 1000 kg/m^3
  viscosity: 0.4 Pa s
  lattice: {spacing: 0.375 mm, lo: [-15.75 mm, -15.75 mm, 0 mm], hi: [15.75 mm, 15.75 mm, 1.5 mm]}
  collision: trt
  tau: 0.6
  boundaries:
    - {name: plates, no_slip: {}, faces: [z_min, z_max]}
    - {name: outlet, pressure: {value: 0 Pa}, faces: [x_min, x_max, y_min, y_max], behind_walls: [pistons]}
    - {name: inlet, pressure: {value: 0 Pa}, inside: {cylinder: {radius: 3.5 mm, from: -1 mm, to: 3 mm}}}
  fracture: {cells: [84, 84, 4], slice: 2, lo: [-15.75 mm, -15.75 mm, 0 mm], hi: [15.75 mm, 15.75 mm, 1.5 mm]}
stages:
  - name: compact
    cohesion: 0 Pa
    walls:
      - {wall: pistons, servo: {force: 0.1 N, max_speed: 0.1 m/s}}
    until: {static: {kinetic_energy_per_grain: 1e-11 J}, max_time: 2 s}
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
      - {boundary: inlet, value: 5 kPa, ramp_time: 0.01 s}
    until: {time: 0.05 s}
