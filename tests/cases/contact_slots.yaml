# Not a study: a small valid case that selects the contact-law slots other than the default
# (a linear spring-dashpot, constant-torque rolling resistance, no cohesion law), so that
# `check` and tests/apps cover them and docs/case_reference.md documents their keys; the side
# wall is frictionless against the grains through a per-pair coefficient.
name: contact_slots
seed: 4
materials:
  - {density: 2650 kg/m^3, young: 1e7 Pa, poisson: 0.15, friction: 0.5, restitution: 0.3, rolling_friction: 0.1}
  - {density: 2650 kg/m^3, young: 1e7 Pa, poisson: 0.15, friction: 0.5, restitution: 0.3, rolling_friction: 0.1}
pairs:
  - {materials: [0, 1], friction: 0, rolling_friction: 0, restitution: 0.5, cohesion_scale: 1}
contact: {normal: linear, tangential: history, cohesion: none, rolling: cdt, linear_overlap: 0.02}
domain: {lo: [-4 mm, -4 mm, -1 mm], hi: [4 mm, 4 mm, 9 mm], periodic: {x: false, y: false, z: false}}
particles:
  insert:
    count: 40
    region: {box: {lo: [-3 mm, -3 mm, 0.5 mm], hi: [3 mm, 3 mm, 8 mm]}}
    diameter: {distribution: fixed, value: 1 mm}
walls:
  - {name: bottom, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}
  - {name: side, material: 1, cylinder: {radius: 3.8 mm, from: 0, to: 9 mm, grains_inside: true}}
time: {mode: auto, gravity: true, policy: refuse}
stages:
  - name: pour
    until: {time: 20 ms}
    checkpoint: false
