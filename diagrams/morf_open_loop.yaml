description: MORF walking open loop (NA) with the built-in CPG tripod gait at a fixed frequency
duration: 20.0
seed: 1
robot:
  name: morf
controller:
  pattern: cpg
  phi0: 0.2
  adaptation: !NoAdaptation {}
