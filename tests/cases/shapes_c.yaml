# Not a study: the remaining shapes for `check` and the key reference (see shapes_a.yaml): a
# cylindrical insertion region, a box exclusion, a fluid boundary inside an octagon and one
# outside a box.
name: shapes_c
materials:
  - {density: 2650 kg/m^3, young: 1e7 Pa, poisson: 0.15, friction: 0.5, restitution: 0.5}
domain: {lo: [-6 mm, -6 mm, -1 mm], hi: [6 mm, 6 mm, 11 mm], periodic: {x: false, y: false, z: false}}
particles:
  insert:
    count: 20
    region: {cylinder: {radius: 4 mm, from: 1 mm, to: 9 mm}}
    exclude: {box: {lo: [-1 mm, -1 mm, 0], hi: [1 mm, 1 mm, 10 mm]}}
    diameter: {distribution: uniform, min: 0.9 mm, max: 1.1 mm}
walls:
  - {name: bottom, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
time: {mode: auto}
fluid:
  viscosity: 1 mPa s
  lattice: {spacing: 1 mm}
  tau: 0.8
  boundaries:
    - {name: source, pressure: {value: 0 Pa}, inside: {octagon: {inradius: 1 mm, from: -1 mm, to: 11 mm}}}
    - {name: sink, pressure: {value: 0 Pa}, outside: {box: {lo: [-5 mm, -5 mm, -1 mm], hi: [5 mm, 5 mm, 11 mm]}}}
stages:
  - name: settle
    until: {time: 1 ms}
    checkpoint: false
