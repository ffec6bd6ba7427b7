# E9 (Paper III Fig. 6d): MORF-D (middle legs lifted) learning from scratch
# (the no-prior weights) vs from the healthy policy, semi-indirect encoding,
# Paper III's roll-out of 5 s. The prior is Paper III's: the converged
# semi-indirect policy of the healthy MORF, learned here (the bundled
# base_walking_semi_indirect_s1: E8's semi_indirect condition, seed 1; its
# provenance is in the policy file's metadata). Scratch runs 200 iterations
# after the baseline (Paper III's 133 simulated minutes are about 200
# iterations of 8 x 5 s); the prior 100 (published: converged in about 20).
# Full run:
#   morf-drake learn studies/e9_morf_d_prior.yaml --out results/e9 --workers 2
# Supply: 14.8 V (MORF's nominal, the roll-outs' default; Paper III simulates no supply).
id: E9
description: >-
  MORF-D, semi-indirect encoding, 5 s roll-outs: PIBB from scratch vs from
  the converged semi-indirect healthy-MORF policy; iterations and simulated
  minutes the prior-initialised run needs to reach the from-scratch final
  reward.
task: base_walking
set:
  - encoding=semi_indirect
  - rollout.middle_legs_lifted=true
  - rollout.duration=5.0
  - "rollout.set=[robot.time_step=0.008]"
seeds: [1, 2, 3]
conditions:
  - {name: scratch, set: [pibb.iterations=200]}
  - name: prior
    set:
      - pibb.iterations=100
      - "initial.weights=[]"
      - initial.policy=base_walking_semi_indirect_s1
evaluate_time_step: 0.004
reach_condition: scratch
published: >-
  Semi-indirect and direct encodings learn MORF-D walking, indirect barely
  moves; prior knowledge (the converged semi-indirect healthy-MORF policy)
  cuts the learning time from 133 min to 13 min of simulated time (5 runs,
  8 roll-outs x 5 s per iteration).
# The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
scoreboard:
  id: E9
  title: "MORF-D from scratch vs from the healthy policy"
  verdict: not reproduced
  reason: "so far the prior saves little learning time; it is now Paper III's semi-indirect healthy policy; the full run (3 seeds, scratch 200 iterations) is not done yet (studies/e9_morf_d_prior.md)"
  published: "semi-indirect/direct work, indirect barely moves; the prior cuts 133 min to 13 min (Paper III Fig. 6d)"
  command: "morf-drake study studies/e9_morf_d_prior.yaml --out results/e9 --workers 2"
