description: "E4: heavy sled leg with NA (fixed frequency); Paper I power reduction (current -1.5 A) from 60 s to 120 s"
duration: 180.0
seed: 1
robot:
  name: sled_heavy
controller:
  pattern: cpg
  phi0: 0.45
  tracking_error:
    form: amplitude
    joints: [BC]
  adaptation: !NoAdaptation {}
perturbations:
  current:
    - {time: 60.0, reduction: 1.5}
    - {time: 120.0, reduction: 0.0}
