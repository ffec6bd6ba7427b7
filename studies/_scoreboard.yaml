# The reproduction scoreboard's entries for the thesis experiments that have no
# study YAML file of their own (SPEC 4). A study file's own `scoreboard`
# section (report.scoreboard in a simulation study, scoreboard in a learning
# study) takes the id over from here. `morf-drake scoreboard RESULTS_ROOT
# --out docs/reproduction.md` writes the page from both.
experiments:
  - id: E12
    title: "obstacle course with three primitive modules, one disabled mid-run"
    study: e12_obstacle_course.yaml
    verdict: reproduced in kind
    reason: "with the reference's learned base and modules (one run per fault window, not our own learned modules yet): the run completes with the obstacle module off and on, the motor output while it is off equal bit for bit to the controller without it; switched off during the climb MORF stalls at the plate (studies/e12_obstacle_course.md)"
    published: "course completed; disabling a module leaves the rest working (Paper IV Fig. 4)"
    command: "morf-drake study studies/e12_obstacle_course.yaml --out results/e12 (policy: see the file's header)"
  - id: E14
    title: "DIL online over learned base, steering and step-climbing patterns"
    study: e14_course.yaml
    verdict: not reproduced
    reason: "with our learned patterns (the composed policy of seed 1 of each) over 3 x 10 trials on the 1/240 s plant: the DIL has the lowest CoT and the heading errors are ordered as published, and it runs lower on the steps than in the slow stretch before them, but it reaches only 0.45 Hz on the course's straight (published 1.13 Hz), rises while steering, the raw tracking error is higher at 0.30 Hz than with the DIL, and neither fixed frequency is stuck on our 0.04 m steps (studies/e14_course.md)"
    command: "morf-drake study studies/e14_course.yaml --out results/e14 --workers 2 (policy: see the file's header)"
    published: "straight walking adapts to 1.13 Hz, lower during complex patterns; lowest CoT with the DIL; fixed 1.6 Hz stuck on steps 66.67 % of the time (Paper V Figs. 3–4)"
