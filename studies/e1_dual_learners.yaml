# E1: one command: morf-drake study studies/e1_dual_learners.yaml --out results/e1
# (3 trials of the learner alone, a few seconds). No robot and no supply: the
# learner's output feeds back as its own error (morf_drake.study.setpoint).
description: >-
  E1 (Papers I/II Figs. 2-3): the Dual Learner and the Dual Integral Learner
  alone, in the setpoint loop e(n) = f(n) - x(n-1) at 60 Hz, against a square
  wave 0 -> +1 -> -1 (brief) -> +1: the steady-state error at the end of each
  plateau, and savings (a faster second rise) after the brief -1.
base:
  setpoint_loop:
    parameters: paper1
    levels: [0.0, 1.0, -1.0, 1.0]
    # 2 s at 0, 20 s at +1 (the DIL settles below 1e-3 in about 13 s), a brief
    # 1 s at -1 (x goes below its initial value while the slow memory still
    # holds the +1), 20 s at +1.
    plateaus: [2.0, 20.0, 1.0, 20.0]
seeds: 1        # the loop is deterministic: more seeds repeat the same trial
conditions:
  - {name: DL_paper1, set: [setpoint_loop.learner=dl, setpoint_loop.parameters=paper1]}
  - {name: DIL_paper1, set: [setpoint_loop.learner=dil, setpoint_loop.parameters=paper1]}
  # Not in the SPEC's table: the per-trial DL set of Smith et al. 2006 (A_f 0.92,
  # A_s 0.996, B_f 0.03, B_s 0.004), slow enough to show savings with the DL.
  - {name: DL_smith2006, set: [setpoint_loop.learner=dl, setpoint_loop.parameters=smith2006]}
record:
  timeseries: true
report:
  # The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
  scoreboard:
    id: E1
    title: "DL and DIL against a square-wave setpoint"
    verdict: reproduced
    reason: "the DIL removes the steady-state error and rises faster the second time; the DL keeps its error, and shows savings with a slow enough set (Smith et al. 2006)"
    published: "both show savings and spontaneous recovery; the DIL removes the steady-state error, the DL does not (Papers I/II Figs. 2-3)"
    command: "morf-drake study studies/e1_dual_learners.yaml --out results/e1"
  title: "E1: the Dual Learner and the Dual Integral Learner against a square-wave setpoint"
  figures:
    - {kind: timeseries, y: setpoint, title: "setpoint f"}
    - {kind: timeseries, y: x, title: "learner output x (setpoint 0, +1, -1, +1)"}
    - {kind: timeseries, y: error, title: "error e(n) = f(n) - x(n-1)"}
    - {kind: timeseries, y: slow, title: "slow process x_s"}
    - {kind: timeseries, y: fast, title: "fast process x_f"}
  tables:
    - kind: summary
      metrics: [end_error_2, end_error_4, rise_time_first, rise_time_second, savings,
                x_before_relearning]
  published:
    - quantity: "steady-state error at the end of the last +1 plateau, DIL"
      published: "removed (DIL: e -> 0)"
      value: 0.0
      metric: end_error_4
      where: [condition=DIL_paper1]
      digits: 2
    - quantity: "steady-state error at the end of the last +1 plateau, DL"
      published: "remains (DL: e = f / (1 + B_f/(1-A_f) + B_s/(1-A_s)))"
      metric: end_error_4
      where: ["condition=DL_paper1,DL_smith2006"]
      group_by: [condition]
    - quantity: "savings: first minus second 90 % rise time (s)"
      published: "> 0 for both learners (savings); the DL with the Paper I set settles within two steps"
      metric: savings
      group_by: [condition]
    - quantity: "x at the end of the brief -1 plateau (below 0: relearning starts lower)"
      published: "the second rise starts below the output before learning"
      metric: x_before_relearning
      group_by: [condition]
  notes: |
    ## What the rows show

    **Published** (Papers I/II Figs. 2-3): both learners show savings (a
    faster rise on relearning) and spontaneous recovery; the DIL removes the
    steady-state error, the DL does not. For the DL this needs a slow enough
    parameter set (e.g. Smith et al. 2006): with the Paper I set it settles
    within two steps.

    **Ours** (the rows above): the DIL's error at the end of each +1 plateau
    is of order 1e-5 and its second rise is faster than its first although
    it starts from below zero. The DL keeps the steady-state error
    1/(1 + B_f/(1-A_f) + B_s/(1-A_s)) (about 0.78 with the Paper I set, 0.42
    with Smith et al.'s); with the Paper I set (A_s = 0.4) it settles within
    one 60 Hz step, so both rises take one step and it shows no savings, as
    the thesis says; with Smith et al.'s set it shows the classic savings.

    The rise time is the time from the onset of a +1 plateau until x first
    reaches 90 % of the value x settled to at the end of the first +1
    plateau. The -1 plateau is brief on purpose, as in the papers: the
    learners are linear, so after a plateau long enough to settle they keep
    no memory of the earlier +1 and the next rise is the same normalised
    step response (no savings).

    Short variant (CI, under a second):
    `morf-drake study studies/e1_dual_learners.yaml --out OUT --set "base.setpoint_loop.plateaus=[0.5, 4, 0.5, 4]"`
