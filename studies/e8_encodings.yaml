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
# The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
scoreboard:
  id: E8
  title: "PIBB base walking with four encodings"
  verdict: reproduced in kind
  reason: "indirect learns walking in about the published simulated time and semi-indirect reaches the highest return, but not the lowest CoT; CPG-only stays low (studies/e8_encodings.md)"
  published: "MORF walks after 13 min (indirect); semi-indirect: highest return, lowest CoT; CPG-only cannot reach high returns (Paper III Figs. 6–7)"
  command: "morf-drake study studies/e8_encodings.yaml --out results/e8 --workers 2"
