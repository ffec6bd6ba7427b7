# The reproduction scoreboard's entries for the thesis experiments that have no
# study YAML file of their own (SPEC 4). A study file's own `scoreboard`
# section (report.scoreboard in a simulation study, scoreboard in a learning
# study) takes the id over from here. `morf-drake scoreboard RESULTS_ROOT
# --out docs/reproduction.md` writes the page from both.
experiments:
  - id: E1
    title: "DL and DIL against a square-wave setpoint"
    study: e1_dual_learners/run.py
    verdict: reproduced
    reason: "the DIL removes the steady-state error and rises faster the second time; the DL keeps its error, and shows savings with a slow enough set (Smith et al. 2006)"
    published: "both show savings and spontaneous recovery; the DIL removes the steady-state error, the DL does not (Papers I/II Figs. 2–3)"
    summary_file: e1_summary.json
    summary_label: run
    summary_fields: [end_errors, rise_time_first_s, rise_time_second_s]
    command: "python studies/e1_dual_learners/run.py --out results/e1"
  - id: E12
    title: "obstacle course with three primitive modules, one disabled mid-run"
    verdict: not yet built
    reason: "no study yet"
    published: "course completed; disabling a module leaves the rest working (Paper IV Fig. 4)"
  - id: E13
    title: "advanced modules: pipe, wall climbing, high and low obstacles, narrow gap"
    verdict: not yet built
    reason: "no study yet"
    published: "each learned in ≈ 28 min simulated time on average (Paper IV Fig. 5)"
  - id: E14
    title: "DIL online over learned base, steering and step-climbing patterns"
    verdict: not yet built
    reason: "no study yet"
    published: "straight walking adapts to 1.13 Hz, lower during complex patterns; lowest CoT with the DIL; fixed 1.6 Hz stuck on steps 66.67 % of the time (Paper V Figs. 3–4)"
