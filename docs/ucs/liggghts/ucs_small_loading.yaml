# softsand's side of the LIGGGHTS comparison (README.md here): the loading stage of
# cases/ucs_small.yaml from the grains exported by `softsand export` (seat.data, next to
# this file), so without the contact history (tangential springs) that a restart from the
# checkpoint carries. The plates at the exported heights (seat.walls.in); the material,
# cohesion and loading of ucs_small's `compress` stage; the time step as ucs_small's
# automatic one (the same expected overlap; --set time.mode=adaptive for the second point).
name: ucs_small_loading
materials:
  - {density: 2650 kg/m^3, young: 1e7 Pa, poisson: 0.15, friction: 0.7, restitution: 0.055}
domain: {lo: [-25 mm, -25 mm, -2 mm], hi: [25 mm, 25 mm, 70 mm], periodic: {x: false, y: false, z: false}}
particles: {file: seat.data}
walls:
  - {name: bottom, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
  - {name: top, plane: {point: [0, 0, 0.040123606229311888], normal: [0, 0, -1]}}
time: {mode: auto, expected_overlap: 0.2242}
stages:
  - name: compress
    cohesion: 3e5 Pa
    strain_wall: top
    walls:
      - {wall: top, velocity: [0, 0, -2.5 mm/s]}
    until: {strain: 0.06, max_time: 10 s}
    checkpoint: false
