# Not a study: a small valid case whose grains come from a CSV particle file next to it
# (particles.file is relative to the case file's folder), an insertion-free case for `check`
# and for the key reference (see shapes_a.yaml).
name: shapes_b
materials:
  - {density: 2650 kg/m^3, young: 1e7 Pa, poisson: 0.15, friction: 0.5, restitution: 0.5}
domain: {lo: [-3 mm, -3 mm, 0], hi: [3 mm, 3 mm, 3 mm], periodic: {x: false, y: false, z: false}}
particles: {file: shapes_b.csv}
walls:
  - {name: bottom, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
time: {mode: auto}
stages:
  - name: drop
    until: {time: 1 ms}
    checkpoint: false
