# Not a study: a small valid case that uses the shapes the shipped cases do not (a box
# insertion region, an octagonal exclusion, rectangle and cylinder walls, box and octagon
# keep_inside regions, fluid boundaries inside a box and outside a cylinder), so that `check`
# covers them and docs/case_reference.md documents their keys (scripts/make_case_reference.sh).
name: shapes_a
seed: 2
materials:
  - {density: 2650 kg/m^3, young: 1e7 Pa, poisson: 0.15, friction: 0.5, restitution: 0.5}
  - {density: 2650 kg/m^3, young: 1e8 Pa, poisson: 0.2, friction: 0.3, restitution: 0.5}
domain: {lo: [-6 mm, -6 mm, -1 mm], hi: [6 mm, 6 mm, 11 mm], periodic: {x: false, y: false, z: false}}
particles:
  insert:
    count: 20
    material: 0
    region: {box: {lo: [-4 mm, -4 mm, 1 mm], hi: [4 mm, 4 mm, 9 mm]}}
    exclude: {octagon: {inradius: 1 mm, from: 0, to: 10 mm}}
    diameter: {distribution: fixed, value: 1 mm}
walls:
  - {name: bottom, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
  - {name: lid, material: 1, rectangle: {centre: [0, 0, 10 mm], normal: [0, 0, -1], u_axis: [1, 0, 0], half_u: 5 mm, half_v: 5 mm}}
  - {name: side, cylinder: {radius: 5 mm, from: 0, to: 10 mm, grains_inside: true}}
time: {mode: auto}
fluid:
  viscosity: 1 mPa s
  lattice: {spacing: 1 mm}
  tau: 0.8
  boundaries:
    - {name: source, pressure: {value: 0 Pa}, inside: {box: {lo: [-1 mm, -1 mm, -1 mm], hi: [1 mm, 1 mm, 11 mm]}}}
    - {name: sink, pressure: {value: 0 Pa}, outside: {cylinder: {radius: 5.5 mm, from: -1 mm, to: 11 mm}}}
stages:
  - name: settle
    keep_inside: {box: {lo: [-4.5 mm, -4.5 mm, 0], hi: [4.5 mm, 4.5 mm, 10 mm]}}
    until: {time: 1 ms}
    checkpoint: false
  - name: trim
    keep_inside: {octagon: {inradius: 4.5 mm, from: 0, to: 10 mm}}
    until: {time: 1 ms}
    checkpoint: false
