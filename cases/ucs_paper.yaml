# Unconfined compression at the seed paper's size (Gago et al., Section 4): a cylinder of
# D = 5 cm and h = 10 cm (~1e5 grains) cut from 5e5 loose grains compacted by 8 pistons.
# Not run in CI: `softsand check cases/ucs_paper.yaml` prints its predicted run time.
# The octagon is sized so that 5e5 grains at a packing fraction of ~0.6 fill it to an
# inradius of ~62 mm (pistons 51 mm x 100 mm, so the paper's F_lat = 166 N is ~33 kPa).
# The pistons' force is ramped down before removal (see ucs_small.yaml).
name: ucs_paper
seed: 1
materials:
  - {density: 2650 kg/m^3, young: 1e7 Pa, poisson: 0.15, friction: 0.7, restitution: 0.055}
domain: {lo: [-95 mm, -95 mm, -2 mm], hi: [95 mm, 95 mm, 102 mm], periodic: {x: false, y: false, z: false}}
particles:
  insert:
    count: 500000
    region: {octagon: {inradius: 87.2 mm, from: 0.05 mm, to: 99.95 mm}}
    diameter: {distribution: truncated_normal, mean: 1.363 mm, sd: 0.3 mm, min: 0.9 mm, max: 1.8 mm}
walls:
  - {name: bottom, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
  - {name: top, plane: {point: [0, 0, 100 mm], normal: [0, 0, -1]}}
  - {name: pistons, octagon: {inradius: 87.4 mm, from: 0, to: 100 mm}}
time: {mode: adaptive, max_overlap_ratio: 0.6}  # the step from the current contacts, as cases/ucs_small.yaml
# The overlap watchdog at 0.6 of the smaller radius, not the default 0.4: these soft grains
# (Y = 1e7 Pa) reach 0.4 physically under the pistons' 33 kPa. Measured at t = 0.64 s of the
# compaction (pistons at 127 N of 166 N): 1.42e6 contacts, overlap / smaller radius mean 0.059,
# 99th percentile 0.146, 99.99th 0.266, largest 0.399 (small grains wedged against large ones
# at the plates), growing smoothly with the load; the default stopped the run there.
stages:
  - name: compact
    cohesion: 0 Pa
    walls:
      - {wall: pistons, servo: {force: 166 N, max_speed: 0.05 m/s}}
    until: {static: {kinetic_energy_per_grain: 1e-12 J}, max_time: 5 s}
  - name: cement
    cohesion: 3e5 Pa
    walls:
      - {wall: top, servo: {force: 30 N, max_speed: 0.01 m/s}}
    until: {static: {kinetic_energy_per_grain: 1e-12 J, min_time: 0.02 s}, max_time: 3 s}
  - name: unload
    walls:
      - {wall: pistons, servo: {force: 0 N, max_speed: 0.01 m/s, ramp_time: 0.1 s}}
    until: {time: 0.2 s}
  - name: core
    remove_walls: [pistons]
    keep_inside: {cylinder: {radius: 25 mm, from: -2 mm, to: 102 mm}}
    walls:
      - {wall: top, fixed: true}
    until: {static: {kinetic_energy_per_grain: 1e-12 J}, max_time: 3 s}
  - name: seat      # the top plate released to a seating load, as in cases/ucs_small.yaml: 10 mN
    walls:          # is 5 Pa on this core. Delete this stage for the paper's protocol (loading
                    # straight from the fixed plate); core's checkpoint starts either.
      - {wall: top, servo: {force: 10 mN, max_speed: 0.01 m/s}}
    until: {static: {kinetic_energy_per_grain: 1e-12 J}, max_time: 2 s}
  - name: compress
    strain_wall: top
    walls:
      - {wall: top, velocity: [0, 0, -2.5 mm/s]}
    vtk_every: 0.2 s
    until: {strain: 0.06, post_peak: {drop: 0.4, after_strain: 0.01}}
