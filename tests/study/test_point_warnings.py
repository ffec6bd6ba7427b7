"""Values without effect (events after the end) are judged on each point's own scenario."""

import textwrap
import warnings

from morf_drake.scenario import ScenarioWarning
from morf_drake.study.engine import run_study
from morf_drake.study.spec import load_study

# sled_light_dil's current steps are at 60 s and 120 s; the base shortens every
# point to 0.3 s and the condition moves the steps inside it.
STUDY = """
base: {duration: 0.3}
axes:
  - {key: controller.phi0, values: "0.2,0.3"}
conditions:
  - name: moved
    scenario: sled_light_dil
    set:
      - controller.adaptation.start_delay_steps=0
      - "perturbations.current=[{time: 0.1, reduction: 0.5}, {time: 0.2, reduction: 0.0}]"
  - name: late
    scenario: sled_light_dil
    set:
      - controller.adaptation.start_delay_steps=0
      - "perturbations.current=[{time: 0.1, reduction: 0.5}, {time: 5.0, reduction: 0.0}]"
"""


def _messages(caught):
    return [str(w.message) for w in caught if issubclass(w.category, ScenarioWarning)]


def test_a_condition_that_moves_the_events_into_a_shortened_run_warns_nothing(tmp_path):
    path = tmp_path / "study.yaml"
    path.write_text(textwrap.dedent(STUDY))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        study = load_study(path)
    # Loading judges no event against a duration a condition or an axis may change.
    assert _messages(caught) == []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        outcome = run_study(study, tmp_path / "out", workers=1, report=False)
    assert outcome.ok == 4
    msgs = _messages(caught)
    # Only the late step of the "late" condition has no effect: one line for its two points.
    assert len(msgs) == 1, msgs
    assert msgs[0].startswith("condition late: perturbations.current[1].time = 5 s")
    assert "after the end of the run (duration 0.3 s)" in msgs[0]
