"""Study report figures: readable axis labels with units, a frequency axis for φ, defaults."""

import pytest

from morf_drake.cli import main
from morf_drake.study.report import axis_label, figure_title, is_phi, quantity_unit
from morf_drake.study.spec import FigureSpec


def test_axis_labels_name_the_quantity_and_its_unit():
    units = {"final_phi": "rad/step", "cost_of_transport": "1", "mean_tracking_error": "rad"}
    assert axis_label("final_phi", units) == "final φ (rad/step)"
    assert axis_label("controller.phi0", units) == "φ0 (rad/step)"  # scenario_fields.yaml
    assert axis_label("robot.supply_voltage", units) == "supply voltage (V)"
    assert axis_label("cost_of_transport", units) == "cost of transport (dimensionless)"
    assert axis_label("mean_tracking_error", units) == "mean tracking error (rad)"
    # An adaptation field: the unit of the variants' entry.
    assert quantity_unit("controller.adaptation.phi_max", {}) == "rad/step"
    assert is_phi("controller.phi0") and is_phi("final_phi") and not is_phi("robot.friction")


def test_default_titles_say_what_is_plotted_against_what():
    spec = FigureSpec(kind="curve", x="controller.phi0", y="final_phi", group="condition")
    assert figure_title(spec, {}) == ("final φ against φ0, per condition (mean ± SD over trials)")
    assert figure_title(FigureSpec(kind="bars", y="cost_of_transport"), {}).startswith(
        "cost of transport per condition"
    )
    assert figure_title(FigureSpec(title="mine", y="x"), {}) == "mine"


@pytest.mark.filterwarnings("ignore")
def test_a_one_axis_sweep_writes_metric_against_axis_figures(tmp_path, capsys):
    out = tmp_path / "sweep"
    argv = ["sweep", "sled_light_none", "--axis", "controller.phi0=0.2,0.3"]
    argv += ["--duration", "0.25", "--out", str(out), "--workers", "1", "--no-progress"]
    assert main(argv) == 0
    figures = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert "final_phi_against_controller_phi0.png" in figures, figures
    assert "mean_tracking_error_against_controller_phi0.png" in figures, figures
    report = (out / "report.md").read_text()
    assert "## Figures" in report
    assert "![final φ against φ0 (mean ± SD over trials)]" in report
    assert len(figures) == 3  # at most DEFAULT_FIGURES by default


def test_an_axis_with_an_empty_unit_in_units_json_takes_the_fields_unit():
    assert axis_label("controller.phi0", {"controller.phi0": ""}) == "φ0 (rad/step)"
