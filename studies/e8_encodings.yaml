# E8 (Paper III Figs. 6-7): PIBB learning of MORF's CPG-RBF base weights with
# indirect, semi-indirect and direct encodings against the CPG-only baseline
# (an amplitude and an offset per joint group). Full run:
#   morf-drake learn studies/e8_encodings.yaml --out results/e8 --workers 2
# Supply: 14.8 V (MORF's nominal, the roll-outs' default; Paper III simulates no supply).
id: E8
description: >-
  MORF base walking learned by PIBB from the reference's no-prior weights:
  indirect, semi-indirect, direct encodings vs CPG-only (which starts from
  the CPG's standard oscillating output, as Paper III); 5 seeds each.
task: base_walking
set:
  - "rollout.set=[robot.time_step=0.008]"
seeds: [1, 2, 3, 4, 5]
conditions:
  - {name: indirect, set: [encoding=indirect]}
  - {name: semi_indirect, set: [encoding=semi_indirect]}
  - {name: direct, set: [encoding=direct]}
  # Start (Paper III: "the CPG alone starts with its standard oscillating
  # output, already enabling it to walk from iteration 0"): every joint
  # follows the CPG's own signal at the CPG's amplitude (0.198 rad,
  # encodings.CPG_AMPLITUDE) about the standing posture of the no-prior
  # weights (BC 0, CF 2.0595, FT -0.04 rad). BC takes -o0: with +o0 the same
  # gait walks backwards on MORF (BC +z moves a left foot backward).
  - name: cpg_only
    set: [encoding=cpg_only, "initial.cpg_only=[-0.198, 0.198, 0.198, 0, 2.0595, -0.04]"]
evaluate_time_step: 0.004
reference_policy: "reference:cpg_rbfn_framework/RL_job_base.json"
reference_logs: true
published: >-
  MORF learns walking in 13 min of simulated time with indirect encoding;
  semi-indirect reaches the highest return and lowest CoT for MORF; CPG-only
  cannot reach high returns (5 runs x 350 iterations x 8 roll-outs x 5 s).
# Paper III's "13 minutes" is the simulated learning time to convergence:
# each condition is timed to 90 % of its own rise (as E13 is).
reach_own_fraction: 0.9
# The return and the distance walked in a roll-out (the gait itself).
reach_own_quantities: [reward, distance]
published_rows:
  # Paper III Fig. 6c (MORF): semi-indirect converges to the highest return,
  # indirect above direct ("MORF is still relatively regular, which is also
  # one reason why indirect encoding results in a higher return than direct").
  - {quantity: "ordering of the final return", published: "semi-indirect > indirect > direct (Paper III Fig. 6c)", metric: final_reward, stat: order, order: [semi_indirect, indirect, direct], where: ["condition=semi_indirect,indirect,direct"]}
  - {quantity: "final return, CPG-only", published: "cannot reach high returns (Paper III Fig. 6c)", metric: final_reward, where: [condition=cpg_only], stat: mean_sd}
  # Fig. 7: "for all three robots, semi-indirect encoding results in the most
  # energy efficient locomotion"; CPG-only has no CoT bar there.
  - {quantity: "ordering of the CoT of the best policy (4 ms)", published: "semi-indirect lowest of the three encodings (Paper III Fig. 7)", metric: eval_cot, stat: order, order: [direct, indirect, semi_indirect], where: ["condition=semi_indirect,indirect,direct"], note: "only the lowest is published; the order of the other two is not"}
  - {quantity: "CoT of the best policy (4 ms)", published: "semi-indirect lowest (Paper III Fig. 7)", metric: eval_cot, stat: mean_sd, group_by: [condition]}
# The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
scoreboard:
  id: E8
  title: "PIBB base walking with four encodings"
  verdict: reproduced in kind
  reason: "5 seeds x 101 iterations: the return orders semi-indirect > indirect > direct as published (Welch p < 0.05) and CPG-only stays low (0.63 against 1.20); indirect's gait (distance per roll-out) reaches 90 % of its rise after 21.6 simulated min in the seed mean, 12.8-14.4 min in 3 of 5 seeds (published 13 min), its return only after 51 min; semi-indirect's CoT is not the lowest (0.87 against indirect's 0.72) (studies/e8_encodings.md)"
  published: "MORF walks after 13 min (indirect); semi-indirect: highest return, lowest CoT; CPG-only cannot reach high returns (Paper III Figs. 6–7)"
  command: "morf-drake study studies/e8_encodings.yaml --out results/e8 --workers 2"
  rows: ["ordering of the final return", "final return, CPG-only", "ordering of the CoT"]
