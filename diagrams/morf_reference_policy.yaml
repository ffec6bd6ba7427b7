description: MORF walking with the original learned CPG-RBF base policy (reference JSON format)
duration: 6.0
seed: 1
robot:
  name: morf
controller:
  pattern: cpg_rbf
  phi0: 0.04712388980384690
  hold_time: 1.0
  policy:
    # The original CPG-RBFN-framework file; "reference:" resolves inside the
    # reference material folder (MORF_DRAKE_REFERENCE, or shared/reference
    # beside the checkout). Point it at your own copy to run elsewhere.
    file: reference:cpg_rbfn_framework/RL_job_base.json
    encoding: indirect
    skip_if_missing: true
  adaptation: !NoAdaptation {}
