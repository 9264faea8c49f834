# Miniature of the paper's unconfined compression protocol (a few hundred grains) for ctest.
name: ucs_mini
seed: 3
materials:
  - {density: 2650 kg/m^3, young: 1e7 Pa, poisson: 0.15, friction: 0.7, restitution: 0.055}
domain: {lo: [-15 mm, -15 mm, -1 mm], hi: [15 mm, 15 mm, 9 mm], periodic: {x: false, y: false, z: false}}
particles:
  insert:
    count: 400
    region: {octagon: {inradius: 9.4 mm, from: 0.05 mm, to: 7.95 mm}}
    diameter: {distribution: truncated_normal, mean: 1.363 mm, sd: 0.3 mm, min: 0.9 mm, max: 1.8 mm}
walls:
  - {name: bottom, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
  - {name: top, plane: {point: [0, 0, 8 mm], normal: [0, 0, -1]}}
  - {name: pistons, octagon: {inradius: 9.6 mm, from: 0, to: 8 mm}}
time: {mode: auto}
stages:
  - name: compact
    cohesion: 0 Pa
    walls:
      - {wall: pistons, servo: {force: 0.4 N, max_speed: 0.1 m/s}}
    until: {static: {kinetic_energy_per_grain: 1e-11 J}, max_time: 2 s}
  - name: cement
    cohesion: 3e5 Pa
    walls:
      - {wall: top, servo: {force: 0.4 N, max_speed: 0.01 m/s}}
    until: {static: {kinetic_energy_per_grain: 1e-11 J}, max_time: 2 s}
  - name: unload
    walls:
      - {wall: pistons, servo: {force: 0 N, max_speed: 0.01 m/s, ramp_time: 0.02 s}}
    until: {time: 0.04 s}
  - name: core
    remove_walls: [pistons]
    keep_inside: {cylinder: {radius: 5 mm, from: -1 mm, to: 9 mm}}
    walls:
      - {wall: top, fixed: true}
    until: {static: {kinetic_energy_per_grain: 1e-11 J}, max_time: 2 s}
  - name: compress
    strain_wall: top
    walls:
      - {wall: top, velocity: [0, 0, -10 mm/s]}
    until: {strain: 0.05}
