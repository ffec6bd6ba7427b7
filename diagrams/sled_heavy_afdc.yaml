description: "E4: heavy sled leg with AFDC; Paper I power reduction (current -1.5 A) from 60 s to 120 s"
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
  adaptation: !Afdc
    phase_shift: 0.6283185307179586  # 0.2 pi
    phi_min: 0.03  # the experiments' phi range (the first version's, shared with DIL)
    phi_max: 0.6
perturbations:
  current:
    - {time: 60.0, reduction: 1.5}
    - {time: 120.0, reduction: 0.0}
