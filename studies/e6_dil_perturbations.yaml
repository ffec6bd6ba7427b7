# E6 (SPEC 4; Paper II Figs. 11-12): the DIL (Paper II set) reacting to events.
#  * stand: MORF on the stand (amplitude error, bias 0.008), the front-left
#    foot held from 20 s to 30 s (Fig. 11: "a leg is shortly blocked by hand";
#    phi drops to nearly zero).
#  * walking: MORF walking from phi0 = 0.35, the DIL starting after 5 s; the
#    supply drops 15.5 -> 12.8 V from 60 s to 80 s; the front-left foot is held
#    from 120 s to 130 s (Fig. 12: each adaptation within about 5 s). As
#    published: Paper II's amplitude error of BC0 and its set (bias 0.008).
#  * walking_fm (a labelled extra condition): the bundled scenario's setting,
#    Paper V's delayed forward-model error with bias 0.03, which the walking
#    runs used before; it shows how much of the walking result is the error's
#    form.
#  * stand_uncalibrated, walking_uncalibrated: the same runs with the
#    datasheet servo speed, as before the calibration
#    (robot.servo_speed_scale=1.0), side by side with the calibrated MORF
#    (studies/calibrate_morf_knee.yaml).
#
# Supply: stand 15.5 V (Paper II's supply, as E3 and the calibration: the
# phi before the hold is compared with E3's 0.27); walking 15.5 V, 12.8 V from
# 60 s to 80 s, 15.5 V again (Paper II).
#
#   morf-drake study studies/e6_dil_perturbations.yaml --out results/e6
#
# Short variant (CI, the same events compressed into 12 s and 24 s, the two
# Paper II conditions only):
#   morf-drake study studies/e6_dil_perturbations.yaml --out /tmp/e6 \
#     --set 'conditions=[{name: stand, set: [duration=12, robot.supply_voltage=15.5, "perturbations.blocks[0].start=7", "perturbations.blocks[0].end=9"]}, {name: walking, scenario: morf_walk_dil_events, set: [duration=24, "controller.tracking_error={joints: [BC0], form: amplitude}", controller.adaptation.bias=0.008, controller.adaptation.start_delay_steps=60, "perturbations.supply=[{time: 8.0, voltage: 12.8}, {time: 13.0, voltage: 15.5}]", "perturbations.blocks[0].start=18", "perturbations.blocks[0].end=21"]}]'
description: "E6: DIL (Paper II set, amplitude error) on the calibrated MORF: a leg held on the stand; continuous walking from phi0 = 0.35 through a supply drop and a held leg; the forward-model error as an extra condition; the uncalibrated MORF beside. Supply: stand 15.5 V; walking 15.5 V, 12.8 V from 60 s to 80 s."
base:
  scenario: morf_blocked_leg   # stand, DIL from phi0 0.25, foot0 held 20-30 s
seeds: 1
seed: 6
conditions:
  - {name: stand, set: [robot.supply_voltage=15.5]}
  - name: walking
    scenario: morf_walk_dil_events
    set: ["controller.tracking_error={joints: [BC0], form: amplitude}", controller.adaptation.bias=0.008]
  - {name: walking_fm, scenario: morf_walk_dil_events}
  - {name: stand_uncalibrated, set: [robot.supply_voltage=15.5, robot.servo_speed_scale=1.0]}
  - name: walking_uncalibrated
    scenario: morf_walk_dil_events
    set: ["controller.tracking_error={joints: [BC0], form: amplitude}", controller.adaptation.bias=0.008, robot.servo_speed_scale=1.0]
record:
  window: 10.0
  timeseries: true
report:
  # The reproduction scoreboard's row (morf-drake scoreboard; docs/reproduction.md).
  scoreboard:
    id: E6
    title: "DIL: held leg on the stand; walking through a power drop and a held leg"
    verdict: reproduced in kind
    reason: "φ falls to the learner's floor when a leg is held; walking from φ0 0.35 with Paper II's amplitude error the DIL adapts down (0.316 calibrated, 0.264 at 12.8 V) as published; with the forward-model error it stays near φ0 (0.352, walking_fm); the walking DIL swings about its set point, so most times to adapt are n/a; the held leg takes 8.3 s, not ≈ 5 s"
    published: "φ drops to near zero when blocked; each adaptation within ≈ 5 s (Paper II Figs. 11–12)"
    rows: ["stand: lowest φ held / φ before", "stand: time to adapt to the hold", "walking: time to adapt from φ0 = 0.35 after the DIL starts", "walking: φ adapted at 15.5 V"]
    command: "morf-drake study studies/e6_dil_perturbations.yaml --out results/e6"
  title: "E6 — DIL: a held leg on the stand, and continuous walking through a supply drop and a held leg"
  tables:
    - {kind: comparison, metric: mean_tracking_error, by: condition}
  figures:
    - {kind: timeseries, y: phi, where: [condition=stand], file: phi_stand, title: "stand: φ, foot held (red); learner start (grey)"}
    - {kind: timeseries, y: phi, where: [condition=walking], file: phi_walking, title: "walking: φ, supply 12.8 V (yellow), foot held (red)"}
    - {kind: timeseries, y: tracking_error_filtered, where: [condition=walking], file: error_walking, title: "walking: filtered tracking error"}
    - {kind: timeseries, y: phi, where: ["condition=walking,walking_uncalibrated,walking_fm"], file: phi_walking_conditions, title: "walking: φ, calibrated (Paper II error), uncalibrated, forward-model error"}
  published:
    # Stand (Fig. 11): events 1 = hold, 2 = release.
    - {quantity: "stand: φ before the hold", published: "adapted (Paper II Fig. 8: ≈ 0.27)", value: 0.27, metric: phi_end_0, where: [condition=stand]}
    - {quantity: "stand: lowest φ while held", published: "nearly zero", metric: phi_min_1, where: [condition=stand], note: "the learner's floor phi_min"}
    - {quantity: "stand: lowest φ held / φ before", published: "≈ 0 (the leg stops)", metric: phi_drop_1, where: [condition=stand]}
    - {quantity: "stand: time to adapt to the hold", published: "immediate (< 5 s)", value: 5.0, metric: time_to_adapt_1, where: [condition=stand]}
    - {quantity: "stand: time to re-adapt after release", published: "not reported", metric: time_to_adapt_2, where: [condition=stand]}
    # Walking (Fig. 12): learner start, events 1 = 12.8 V, 2 = 15.5 V, 3 = hold, 4 = release.
    - {quantity: "walking: time to adapt from φ0 = 0.35 after the DIL starts", published: "≈ 5 s", value: 5.0, metric: learner_time_to_adapt, where: [condition=walking]}
    - {quantity: "walking: φ adapted at 15.5 V", published: "below φ0 = 0.35 (lower frequency)", value: 0.35, metric: phi_end_0, where: [condition=walking]}
    - {quantity: "walking: time to adapt to 12.8 V", published: "≈ 5 s", value: 5.0, metric: time_to_adapt_1, where: [condition=walking]}
    - {quantity: "walking: φ at 12.8 V / φ at 15.5 V", published: "< 1 (the DIL lowers the frequency)", metric: phi_drop_1, where: [condition=walking]}
    - {quantity: "walking: φ at 12.8 V", published: "lower than at 15.5 V", metric: phi_end_1, where: [condition=walking]}
    - {quantity: "walking: time to re-adapt to 15.5 V", published: "≈ 5 s", value: 5.0, metric: time_to_adapt_2, where: [condition=walking]}
    - {quantity: "walking: φ back at 15.5 V", published: "the value found initially", metric: phi_end_2, where: [condition=walking]}
    - {quantity: "walking: time to adapt to the held leg", published: "≈ 5 s", value: 5.0, metric: time_to_adapt_3, where: [condition=walking]}
    - {quantity: "walking: lowest φ held / φ before", published: "very low (near zero if held longer)", metric: phi_drop_3, where: [condition=walking]}
    - {quantity: "walking: time to re-adapt after release", published: "not reported", metric: time_to_adapt_4, where: [condition=walking]}
    # Beside: the uncalibrated robot (datasheet servo speed) and the forward-model error (extra).
    - {quantity: "stand, uncalibrated: φ before the hold", published: "adapted (Paper II Fig. 8: ≈ 0.27)", value: 0.27, metric: phi_end_0, where: [condition=stand_uncalibrated]}
    - {quantity: "walking, uncalibrated: φ adapted at 15.5 V", published: "below φ0 = 0.35 (lower frequency)", value: 0.35, metric: phi_end_0, where: [condition=walking_uncalibrated]}
    - {quantity: "walking, uncalibrated: φ at 12.8 V / φ at 15.5 V", published: "< 1 (the DIL lowers the frequency)", metric: phi_drop_1, where: [condition=walking_uncalibrated]}
    - {quantity: "walking, forward-model error (extra): φ adapted at 15.5 V", published: "below φ0 = 0.35 (lower frequency)", value: 0.35, metric: phi_end_0, where: [condition=walking_fm]}
    - {quantity: "walking, forward-model error (extra): φ at 12.8 V / φ at 15.5 V", published: "< 1 (the DIL lowers the frequency)", metric: phi_drop_1, where: [condition=walking_fm]}
    - {quantity: "walking, forward-model error (extra): time to adapt to 12.8 V", published: "≈ 5 s", value: 5.0, metric: time_to_adapt_1, where: [condition=walking_fm]}
  notes: |
    **The protocol, and the calibrated robot.** `stand` and `walking` run
    Paper II's DIL as published: the amplitude error of BC0 with the Paper II
    set and its bias 0.008 (before, the walking run used Paper V's
    forward-model error with bias 0.03, kept as the labelled extra condition
    `walking_fm`). They run the calibrated MORF (the servos' top speed fitted
    to the stand knee, `studies/calibrate_morf_knee.yaml`, nothing else
    changed); `stand_uncalibrated` and `walking_uncalibrated` are the same
    runs with the datasheet servo speed. Whether the walking DIL adapts
    *down* from φ0 = 0.35, as published, is the "φ adapted at 15.5 V" rows. Which
    way φ goes from 0.35 is set by the error's form, not by the calibration:
    compare `walking` and `walking_uncalibrated` (Paper II's amplitude error)
    with `walking_fm` (the forward-model error with bias 0.03, whose set
    point lies near or above 0.35). With Paper II's error the walking DIL swings
    about its set point instead of settling (as in E5), so φ rarely stays
    within the ±5 % band that times an adaptation: those times are n/a or
    long, and `phi_end_i` (the last second before each event) is a sample
    of the swing.

    **How ours is measured.** Events are the perturbation times of each run
    (hold start and end, supply steps), numbered as in `results.csv`
    (`event_time_i`). *Time to adapt* (`time_to_adapt_i`,
    `learner_time_to_adapt`) is the time after the event (or after the
    learner starts) until φ stays within ±5 % of its value at the next event
    (`morf_drake.metrics.time_to_adapt`). `phi_end_i` is the mean φ over the
    last second before the next event, `phi_min_i` the lowest φ in the
    interval, `phi_drop_i = phi_min_i / phi_end_{i-1}`.

    **Where and why ours differs.** The published times come from the
    figures ("within approximately 5 s"); ours are computed from the run.
    While a leg is held the DIL's error jumps by far more than its bias, so φ
    falls within a fraction of a second to the learner's floor `phi_min`
    (0.03 rad/step, 0.29 Hz): "nearly zero" in the paper, where no floor is
    stated. After a release φ climbs back from that floor more slowly than
    it fell (the "re-adapt after release" rows). A ±5 % band around a level
    that itself ripples a few percent (E3's steady ripple) makes the
    re-adaptation times sensitive to where the ripple sits when the band is
    first entered; the φ traces above show the shape. Our walking φ sits
    higher than the paper's (E5 explains why: our servo model's speed limit
    against the gait's amplitude and the knee): where "φ adapted at 15.5 V"
    is above φ0 = 0.35, the learner moved φ up from the paper's "high
    walking frequency" start, not down. One seed, no sensor noise.
