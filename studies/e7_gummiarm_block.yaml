# E7 (SPEC 4; Paper II Fig. 13): the GummiArm sawing (shoulder and elbow) with
# the DIL (Paper II's GummiArm set: half MORF's parameters, bias 0.008),
# started from a low phi0 = 0.0314; the forearm is held from 20 s to 30 s (the
# figure's red zone at 20 s; "a person stepped in front of the arm and blocked
# its motion for a few seconds"). Published: the DIL adapts the frequency
# initially, then slows the arm at once when it is blocked.
#
#   morf-drake study studies/e7_gummiarm_block.yaml --out results/e7
#
# Short variant (CI):
#   morf-drake study studies/e7_gummiarm_block.yaml --out /tmp/e7 \
#     --set 'base.set=[duration=20, "perturbations.blocks[0].start=12", "perturbations.blocks[0].end=15"]'
# Supply: 12 V (the GummiArm's nominal; Paper II states none).
description: "E7: DIL (Paper II GummiArm set) on the GummiArm sawing; the forearm held from 20 s to 30 s"
base:
  scenario: gummiarm_sawing_dil_block
seeds: 1
seed: 7
record:
  window: 10.0
  timeseries: true
report:
  # The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
  scoreboard:
    id: E7
    title: "GummiArm sawing, forearm held"
    verdict: reproduced in kind
    reason: "both phases as in the figure (adapts, then slows at once when held); held, φ goes to the learner's floor, a spring holds the arm instead of a person"
    published: "the DIL adapts first, then slows the arm at once when it is blocked (Paper II Fig. 13)"
    rows: ["time to adapt after the DIL starts", "lowest φ held / φ before", "time to adapt to the hold"]
    command: "morf-drake study studies/e7_gummiarm_block.yaml --out results/e7"
  title: "E7 — GummiArm sawing with the DIL: initial adaptation, then blocked"
  figures:
    - {kind: timeseries, y: phi, file: phi_against_time, title: "GummiArm: φ, forearm held (red); learner start (grey)"}
    - {kind: timeseries, y: tracking_error_filtered, file: error_against_time, title: "GummiArm: filtered tracking error"}
  published:
    # Events: 1 = hold, 2 = release.
    - {quantity: "φ adapted before the hold (φ0 = 0.0314)", published: "above φ0: the DIL adapts the frequency to the arm", value: 0.0314, metric: phi_end_0}
    - {quantity: "time to adapt after the DIL starts", published: "a bit slower than MORF's (≈ 5 s), smaller parameters", value: 5.0, metric: learner_time_to_adapt}
    - {quantity: "lowest φ while held", published: "low: slow arm movement", metric: phi_min_1, note: "the learner's floor phi_min"}
    - {quantity: "lowest φ held / φ before", published: "≪ 1", metric: phi_drop_1}
    - {quantity: "time to adapt to the hold", published: "immediately", metric: time_to_adapt_1}
    - {quantity: "time to re-adapt after release", published: "not reported", metric: time_to_adapt_2}
    - {quantity: "φ after release", published: "not reported", metric: phi_end_2}
  notes: |
    **How ours is measured.** As in E6: events are the hold's start and end
    (`event_time_1`, `event_time_2` in `results.csv`); *time to adapt* is the
    time after the event (or after the learner starts, 2.5 s) until φ stays
    within ±5 % of its value at the next event; `phi_end_i` is the mean φ
    over the last second before the next event, `phi_min_i` the lowest φ in
    the interval and `phi_drop_i = phi_min_i / phi_end_{i-1}`.

    **Where and why ours differs.** The published outcome is qualitative (the
    figure's shape); ours reproduces its two phases: φ rises from φ0 until
    the arm's amplitude error meets the bias, then falls when the forearm is
    held, because the held arm's amplitude error is many times the bias. As
    on MORF (E6), φ falls to the learner's floor `phi_min` (0.03 rad/step),
    where the paper shows a low but unstated value. The forearm is held by a
    spring to the world (2000 N/m), not by a person; the sawing motion and
    the arm are our GummiArm model's, so the adapted φ is not the paper's
    number. The forward model expects 93 % of the commanded amplitude
    (`controller.tracking_error.forward_model_gain`: our compliant arm sags;
    measured at 0.3 Hz). One seed, no sensor noise.
