# Miniature of the paper's unconfined compression protocol (a few hundred grains) for ctest.
name: ucs_mini
seed: 3
materials:
  - {density: 2650 kg/m^3, young: 1e7 Pa, poisson: 0.15, friction: 0.7, restitution: 0.055}
domain: {lo: [-15 mm, -15 mm, -1 mm], hi: [15 mm, 15 mm, 20 mm], periodic: {x: false, y: false, z: false}}
particles:
  insert:
    count: 400
    region: {octagon: {inradius: 9.4 mm, from: 0.05 mm, to: 7.95 mm}}
    diameter: {distribution: truncated_normal, mean: 1.363 mm, sd: 0.3 mm, min: 0.9 mm, max: 1.8 mm}
walls:
  - {name: bottom, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
  - {name: top, plane: {point: [0, 0, 8 mm], normal: [0, 0, -1]}}
  # The pistons reach well above the top plate: in stage (b) the plate retreats to F_v while the
  # pistons keep F_lat, and at high F_lat a weakly cemented pack extrudes upwards (up to 60%
  # here). Pistons only as tall as the initial gap let grains squeeze out between their top
  # edges and the plate (300 of 400 lost at F_lat = 1.33 N, Ch = 1e5 Pa) and crushed the rest.
  - {name: pistons, octagon: {inradius: 9.6 mm, from: -1 mm, to: 18 mm}}
# Overlap watchdog at 70% of the smaller radius (default 40%): at F_lat = 2.67 N (65 kPa) the
# soft grains (Y = 1e7 Pa) carry mean overlaps of 11% and force chains of 35% after compaction;
# with Ch = 5e5 Pa the static Hertz + SJKR equilibrium reaches 55% (mean 20%), and a weak pack
# flowing in stage (b) up to 64%; the same at half the time step (docs/ucs/results.md). 40%
# stopped those runs although nothing was unstable.
# expected_overlap pins the automatic time step to the one of the 8 mm pistons (the estimate
# takes the piston height as the loaded height; the taller pistons would give a larger step).
time: {mode: auto, expected_overlap: 0.2362, max_overlap_ratio: 0.7}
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
  - name: unload           # a ramp long enough for the pistons to end at zero load: pistons removed
    walls:                 # while still pushing (1-4 N left after the old 0.02 s ramp in 0.04 s)
                           # burst the weak samples at F_lat = 2.67 N. (Faster pistons, 0.05 m/s,
                           # burst the weak sample at 0.4 N, Ch = 1e5 Pa instead.)
      - {wall: pistons, servo: {force: 0 N, max_speed: 0.01 m/s, ramp_time: 0.1 s}}
    until: {time: 0.15 s}
  - name: core
    remove_walls: [pistons]
    keep_inside: {cylinder: {radius: 5 mm, from: -1 mm, to: 20 mm}}
    walls:
      - {wall: top, fixed: true}
    until: {static: {kinetic_energy_per_grain: 1e-11 J}, max_time: 2 s}
  - name: compress
    strain_wall: top
    walls:
      - {wall: top, velocity: [0, 0, -10 mm/s]}
    until: {strain: 0.08}          # 8%: the strongest samples peak near 5%; room to see the drop after it
