# E9 (Paper III Fig. 6d): MORF-D (middle legs lifted) learning from scratch
# (the no-prior weights) vs from the healthy base policy (the reference's
# learned base gait, indirect, copied to every leg pair), semi-indirect
# encoding. Full run:
#   morf-drake learn studies/e9_morf_d_prior.yaml --out results/e9 --workers 2
id: E9
description: >-
  MORF-D, semi-indirect encoding: PIBB from scratch vs from the healthy
  policy; iterations and simulated minutes the prior-initialised run needs
  to reach the from-scratch final reward.
task: base_walking
set:
  - encoding=semi_indirect
  - rollout.middle_legs_lifted=true
  - "rollout.set=[robot.time_step=0.008]"
seeds: [1, 2, 3]
conditions:
  - {name: scratch, set: []}
  - name: prior
    set:
      - "initial.weights=[]"
      - "initial.policy=reference:cpg_rbfn_framework/RL_job_base.json"
evaluate_time_step: 0.004
reach_condition: scratch
published: >-
  Semi-indirect and direct encodings learn MORF-D walking, indirect barely
  moves; prior knowledge (the healthy policy) cuts the learning time from
  133 min to 13 min of simulated time.
# The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
scoreboard:
  id: E9
  title: "MORF-D from scratch vs from the healthy policy"
  verdict: not reproduced
  reason: "the prior saves little learning time; our prior is the reference's indirect tripod, not Paper III's semi-indirect policy (studies/e9_morf_d_prior.md)"
  published: "semi-indirect/direct work, indirect barely moves; the prior cuts 133 min to 13 min (Paper III Fig. 6d)"
  command: "morf-drake study studies/e9_morf_d_prior.yaml --out results/e9 --workers 2"
