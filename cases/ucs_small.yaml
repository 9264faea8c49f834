# Unconfined compression of a weakly cemented sample: the seed paper's protocol (Gago et al.,
# Section 4) on a scaled-down sample. This is the README's default main job.
#
# Scaled from the paper (D = 5 cm, h = 10 cm, ~1e5 grains in the core, 5e5 loose):
#   - sample D = 22 mm, h = 40 mm (16 and 29 mean grain diameters), ~6,000 grains in the
#     core and ~9,000 before the cut, so that a run takes minutes on 2 cores;
#   - grains, material and cohesion exactly as in the paper;
#   - lateral piston force scaled with the piston area (paper: 166 N on pistons of about
#     5 cm x 10 cm, i.e. ~33 kPa; here 14 N on 10.8 mm x 40 mm pistons), and the vertical
#     force F_v = 30 N scaled with the plate area to 1.3 N (about 2.4 kPa in both);
#   - loading speed 2.5 mm/s as in the paper, i.e. a 2.5x higher strain rate on the 4x
#     shorter sample (quasi-static check: kinetic energy stays a small fraction of the work).
# The pistons are unloaded with a force ramp before removal (an abrupt removal can burst
# weak samples, as seen in LIGGGHTS for Ch = 1e5 Pa); set stages.2.walls.0.servo.ramp_time
# to 0 for the paper's abrupt removal. The pistons reach above the plates so that a weak pack
# that extrudes in (b) at high F_lat stays confined (docs/ucs/results.md).
# Sweep over the paper's Ch and F_lat at this size: cases/ucs_sweep_small.yaml (results so
# far in docs/ucs/results.md).
name: ucs_small
seed: 1
materials:
  - {density: 2650 kg/m^3, young: 1e7 Pa, poisson: 0.15, friction: 0.7, restitution: 0.055}
domain: {lo: [-25 mm, -25 mm, -2 mm], hi: [25 mm, 25 mm, 70 mm], periodic: {x: false, y: false, z: false}}
particles:
  insert:
    count: 8800
    region: {octagon: {inradius: 18.2 mm, from: 0.05 mm, to: 39.95 mm}}
    diameter: {distribution: truncated_normal, mean: 1.363 mm, sd: 0.3 mm, min: 0.9 mm, max: 1.8 mm}
walls:
  - {name: bottom, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
  - {name: top, plane: {point: [0, 0, 40 mm], normal: [0, 0, -1]}}
  # Pistons reach well above the top plate: in (b) the plate retreats to F_v while the pistons
  # keep F_lat, and at high F_lat a weakly cemented pack extrudes upwards. Pistons only as tall
  # as the initial gap let grains squeeze out between their top edges and the plate (seen on
  # the miniature: 300 of 400 grains lost, the rest crushed past the overlap watchdog).
  - {name: pistons, octagon: {inradius: 18.4 mm, from: -2 mm, to: 66 mm}}
# The adaptive step (dem/README.md): every 50 steps 0.7 x the stability limit of the current
# contacts. Against the automatic step it takes 1.8x fewer steps and moves the UCS by less than
# the scatter between seeds (three seeds each, here and on the miniature's sweep:
# docs/ucs/results.md); `time.mode: auto` gives the fixed automatic step of the whole run.
# expected_overlap pins the starting (automatic) step to the one of 40 mm pistons (the estimate
# takes the piston height as the loaded height). Watchdog at 60% overlap (default 40%): at the
# highest scaled F_lat (65 kPa) with Ch = 5e5 Pa the static Hertz + SJKR equilibrium reaches
# 55% (miniature, same at half the step): deep, but the model's physics, not an instability.
time: {mode: adaptive, expected_overlap: 0.2242, max_overlap_ratio: 0.6}
stages:
  - name: compact          # (a) cohesionless grains pushed by 8 force-controlled pistons
    cohesion: 0 Pa
    walls:
      - {wall: pistons, servo: {force: 14 N, max_speed: 0.05 m/s}}
    until: {static: {kinetic_energy_per_grain: 1e-12 J}, max_time: 3 s}
  - name: cement           # (b) cementation on, pistons keep F_lat, top plate applies F_v
    cohesion: 3e5 Pa
    walls:
      - {wall: top, servo: {force: 1.3 N, max_speed: 0.01 m/s}}
    until: {static: {kinetic_energy_per_grain: 1e-12 J, min_time: 0.02 s}, max_time: 2 s}
  - name: unload           # pistons' force ramped to zero before they are removed; ramp and speed
    walls:                 # (the miniature's 0.01 m/s scaled with the sample size) let them reach
                           # zero load: pistons still pushing when removed burst weak samples at
                           # high F_lat (miniature)
      - {wall: pistons, servo: {force: 0 N, max_speed: 0.02 m/s, ramp_time: 0.1 s}}
    until: {time: 0.15 s}
  - name: core             # (c) walls removed, a cylinder of diameter D cut out, relaxed
    remove_walls: [pistons]
    keep_inside: {cylinder: {radius: 11 mm, from: -2 mm, to: 70 mm}}
    walls:
      - {wall: top, fixed: true}
    until: {static: {kinetic_energy_per_grain: 1e-12 J}, max_time: 2 s}
  - name: seat             # the top plate released to a seating load before the loading: the cut
    walls:                 # sample stays squeezed at about half its strength between the fixed
                           # plates, and an unconfined test starts from a small seating load.
                           # 2 mN is 5 Pa here (0.5% of this sample's UCS; the sweep's weakest
                           # samples hold only tens of Pa). Delete this stage for the paper's
                           # protocol (loading straight from the fixed plate).
      - {wall: top, servo: {force: 2 mN, max_speed: 0.01 m/s}}
    until: {static: {kinetic_energy_per_grain: 1e-12 J}, max_time: 2 s}
  - name: compress         # (d) top plate at constant speed; force on it against strain
    strain_wall: top
    walls:
      - {wall: top, velocity: [0, 0, -2.5 mm/s]}
    vtk_every: 0.04 s
    until: {strain: 0.06}
