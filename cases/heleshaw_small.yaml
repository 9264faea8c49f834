# The paper's fluid-driven fracture test (Section 5) at a quarter of its area: ~1,500
# grains in an octagonal Hele-Shaw cell of ~2.5 cm inradius, gap h = 1.5 mm, central inlet
# of radius 3.5 mm kept free by a cylindrical screen during compaction.
#
# Scaled from the paper: the cell radius (4.8 cm -> ~2.5 cm after compaction), and so the
# grain count. Grain sizes: truncated normal, mean 1.15 mm, sd 0.15 mm, in [0.9, 1.4] mm,
# so that every grain fits the 1.5 mm gap in one layer (the paper's UCS sand, up to 1.8 mm,
# does not); the lattice spacing 0.1875 mm is then 1/6.1 of the mean diameter as in the
# paper and puts exactly 8 cells across the gap. The lateral force 0.2 N per piston gives
# about the paper's lowest UCS confinement (33 N on 5.1e-3 m^2 = 6.5 kPa) on the compacted
# piston faces (~20 mm x 1.5 mm).
#
# The fluid: the paper's 0.1 cP cannot be run on this lattice (tau - 1/2 ~ 1e-4 at the
# acoustic time step of a few kPa; `softsand check --set fluid.viscosity=0.1cP` says why
# and what it would need). The case raises the viscosity to 0.2 Pa s so that tau = 0.6 at a
# time step (5.9 us) that keeps the density variation at 10 kPa below 3%. In the Darcy
# regime of a pack the steady pressure field, and so the seepage force on the grains, does
# not depend on the viscosity; the flow rate scales as 1/mu and the transient as mu
# (docs/heleshaw/results.md shows the effect).
#
# The inlet pressure, 12 kPa, is twice the pack's Sigma (6.1 kPa after cementation): above
# the opening threshold (visible opening starts near 0.4-0.7 Sigma at Ch = 1e5 Pa), so the
# run shows what the paper reports for weakly cemented packs, a widened borehole with short
# fingers (291 cells opened; at 5 kPa, 0.8 Sigma, 108). expected_velocity replaces the
# stability report's Bernoulli bound sqrt(2 p / rho) = 4.9 m/s, which is 20x the largest
# speed measured at 12 kPa (0.22 m/s, Mach 0.012: the flow is Darcy flow through the pack and
# scales with p); the run's watchdog still checks the real Mach number every step.
#
# Run: softsand run cases/heleshaw_small.yaml   (check first: softsand check ...)
name: heleshaw_small
seed: 11
materials:
  - {density: 2650 kg/m^3, young: 1e7 Pa, poisson: 0.15, friction: 0.7, restitution: 0.055}
domain: {lo: [-36 mm, -36 mm, -0.5 mm], hi: [36 mm, 36 mm, 2 mm], periodic: {x: false, y: false, z: false}}
particles:
  insert:
    count: 1500
    region: {octagon: {inradius: 32.5 mm, from: 0 mm, to: 1.5 mm}}
    exclude: {cylinder: {radius: 3.6 mm, from: -1 mm, to: 3 mm}}
    diameter: {distribution: truncated_normal, mean: 1.15 mm, sd: 0.15 mm, min: 0.9 mm, max: 1.4 mm}
walls:
  - {name: bottom, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
  - {name: top, plane: {point: [0, 0, 1.5 mm], normal: [0, 0, -1]}}
  - {name: pistons, fluid_transparent: true, octagon: {inradius: 32.7 mm, from: 0, to: 1.5 mm}}
  - {name: inlet_screen, fluid_transparent: true, cylinder: {radius: 3.5 mm, grains_inside: false, from: 0, to: 1.5 mm}}
time: {mode: auto}
fluid:
  density: 1000 kg/m^3
  viscosity: 0.2 Pa s
  lattice: {spacing: 0.1875 mm, lo: [-30 mm, -30 mm, 0 mm], hi: [30 mm, 30 mm, 1.5 mm]}
  collision: trt
  tau: 0.6
  expected_velocity: 1 m/s
  boundaries:
    - {name: plates, no_slip: {}, faces: [z_min, z_max]}
    - {name: outlet, pressure: {value: 0 Pa}, faces: [x_min, x_max, y_min, y_max], behind_walls: [pistons]}
    - {name: inlet, pressure: {value: 0 Pa}, inside: {cylinder: {radius: 3.5 mm, from: -1 mm, to: 3 mm}}}
  fracture: {cells: [320, 320, 8], slice: 4, lo: [-30 mm, -30 mm, 0 mm], hi: [30 mm, 30 mm, 1.5 mm]}
stages:
  - name: compact
    cohesion: 0 Pa
    walls:
      - {wall: pistons, servo: {force: 0.2 N, max_speed: 0.1 m/s}}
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
      - {boundary: inlet, value: 12 kPa, ramp_time: 0.005 s}
    vtk_every: 0.01 s
    until: {time: 0.05 s}
