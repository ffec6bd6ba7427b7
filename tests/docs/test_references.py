"""The scenario and CLI references agree with the schema, the range checks and the parser."""

import copy
import dataclasses
import math
from pathlib import Path

import pytest

from morf_drake import docs_gen
from morf_drake import scenario as schema

DOCS = Path(__file__).resolve().parents[2] / "docs"


@pytest.mark.parametrize("page", sorted(docs_gen.PAGES))
def test_committed_reference_equals_the_generated_one(page):
    committed = (DOCS / page).read_text(encoding="utf-8")
    assert committed == docs_gen.PAGES[page](), (
        f"docs/{page} is out of date with the code: run `python -m morf_drake.docs_gen docs`"
    )


def test_every_schema_field_is_documented_and_nothing_else():
    keys = [f.key for f in docs_gen.schema_fields()]
    assert len(keys) == len(set(keys))
    assert set(keys) == set(docs_gen.FIELD_DOCS), (
        f"undocumented: {sorted(set(keys) - set(docs_gen.FIELD_DOCS))}; "
        f"not in the schema: {sorted(set(docs_gen.FIELD_DOCS) - set(keys))}"
    )
    # Spot checks that the walk reads the dataclasses, not a copy of them.
    by_key = {f.key: f for f in docs_gen.schema_fields()}
    assert by_key["duration"].default == schema.Scenario().duration
    assert by_key["controller.tracking_error.joints"].default == ["BC0"]
    assert by_key["robot.supply_voltage"].type == "float or null"


_ITEMS = {
    "perturbations.supply": lambda: schema.SupplyStep(time=1.0, voltage=15.0),
    "perturbations.current": lambda: schema.CurrentStep(time=1.0, reduction=0.5),
    "perturbations.blocks": lambda: schema.BlockWindow(body="foot0", start=1.0, end=2.0),
    "perturbations.modules": lambda: schema.ModuleWindow(module="obstacle", start=1.0, end=2.0),
    "perturbations.policy_swaps": lambda: schema.PolicySwap(time=1.0, file="policy.json"),
    "perturbations.servo_slowdowns": lambda: schema.ServoSlowdownZone(start=1.0, end=2.0),
}


def _with_value(key: str, value) -> tuple[schema.Scenario, str]:
    """A default scenario with ``key`` set to ``value``; the dotted field an error names."""
    sc = copy.deepcopy(schema.Scenario())
    if "!" in key:
        head, rest = key.split("!")
        tag, name = rest.split(".")
        sc.controller.adaptation = getattr(schema, tag)()
        setattr(sc.controller.adaptation, name, value)
        if name == "phi_min":  # phi_min must also stay below phi_max: widen that
            sc.controller.adaptation.phi_max = math.nextafter(math.pi, 0.0)
        return sc, f"{head}.{name}"
    if "[]" in key:
        head, name = key.split("[].")
        item = _ITEMS[head]()
        setattr(item, name, value)
        setattr(sc.perturbations, head.split(".")[1], [item])
        if head in ("perturbations.modules", "perturbations.policy_swaps"):
            sc.controller.pattern = "cpg_rbf"
        return sc, f"{head}[0].{name}"
    *path, name = key.split(".")
    obj = sc
    for part in path:
        obj = getattr(obj, part)
    setattr(obj, name, value)
    return sc, key


def _error_field(sc: schema.Scenario):
    try:
        schema.validate_scenario(sc, warn=False)
    except schema.ScenarioError as e:
        return e.field
    return None


def _probes(lo, hi, lo_open, hi_open, integer):
    """(value, inside) pairs just either side of each stated bound."""

    def step(x):
        return 1 if integer else 1e-6 * max(1.0, abs(x))

    out = []
    if lo is not None:
        out += [(lo - step(lo), False), (lo + step(lo), True)]
        out.append((lo, not lo_open))
    if hi is not None:
        out += [(hi + step(hi), False), (hi - step(hi), True)]
        out.append((hi, not hi_open))
    return out


RANGED = sorted(k for k, d in docs_gen.FIELD_DOCS.items() if d.bounds is not None)


@pytest.mark.parametrize("key", RANGED)
def test_stated_range_is_the_enforced_range(key):
    lo, hi, lo_open, hi_open = docs_gen.FIELD_DOCS[key].bounds
    default = {f.key: f.default for f in docs_gen.schema_fields()}[key]
    integer = isinstance(default, int) and not isinstance(default, bool)
    integer = integer or key.endswith(("forward_model_delay", "_steps", "kernels", "seed"))
    for value, inside in _probes(lo, hi, lo_open, hi_open, integer):
        sc, field = _with_value(key, int(value) if integer else float(value))
        got = _error_field(sc)
        if inside:
            assert got != field, f"{key} = {value} is inside the stated range but is refused"
        else:
            assert got == field, f"{key} = {value} is outside the stated range; error on {got}"


def test_cli_reference_lists_every_option_of_every_subcommand():
    from morf_drake.cli.main import make_parser

    text = docs_gen.cli_reference()
    subs = docs_gen._subparsers(make_parser())
    assert {"run", "quickstart", "study", "sweep"} <= set(subs)
    for name, sub in subs.items():
        section = text.split(f"## morf-drake {name}\n", 1)[1].split("\n## ", 1)[0]
        for action in sub._actions:
            for flag in action.option_strings:
                if flag not in ("-h", "--help"):
                    assert f"`{flag}" in section, f"{name} {flag}"


def test_range_text_and_bounds():
    d = docs_gen.FieldDoc("s", "x", "(0, π]", "more")
    assert d.range_text() == "(0, π]; more"
    assert d.bounds == (0, math.pi, True, False)
    assert docs_gen.FieldDoc("s", "x", "[the plant step, 1e6)").bounds == (None, 1e6, False, True)
    assert dataclasses.replace(d, range="").range_text() == "more"


def test_the_cli_reference_has_a_section_for_every_command_and_option():
    """Nested subcommands too (``policy export``, ``policy show``), every option by name."""
    page = (DOCS / "cli_reference.md").read_text(encoding="utf-8")
    sections = {}
    for block in page.split("\n#")[1:]:
        title, _, body = block.lstrip("#").strip().partition("\n")
        sections[title.strip()] = body
    commands = list(docs_gen._all_commands(docs_gen.make_parser()))
    names = [name for name, _ in commands]
    assert "morf-drake policy export" in names and "morf-drake policy show" in names
    for name, parser in commands:
        assert name in sections, f"no section for `{name}`"
        for action in parser._actions:
            if action.dest == "help":
                continue
            for option in action.option_strings:
                assert f"`{option}" in sections[name], (name, option)
            if not action.option_strings:
                assert f"`{action.dest}`" in sections[name], (name, action.dest)


def test_the_readme_synopsis_is_the_parsers():
    readme = (DOCS.parent / "README.md").read_text(encoding="utf-8")
    block = readme.split("## The command line\n\n```\n", 1)[1].split("```\n", 1)[0]
    assert block == docs_gen.synopsis(), (
        "README's command-line synopsis is out of date: paste docs_gen.synopsis()"
    )


def test_docstring_roles_become_cross_references():
    index = {"RunMonitor": "morf_drake.monitor.RunMonitor", "a.b.f": "a.b.f"}
    html = (
        ":class:<code>RunMonitor</code>, :func:<code>~a.b.f</code>, "
        ":meth:<code>Unknown.x()</code>, :py:func:<code>a.b.f()</code>"
    )
    assert docs_gen.crossrefs(html, index) == (
        '<autoref identifier="morf_drake.monitor.RunMonitor" optional><code>RunMonitor</code>'
        '</autoref>, <autoref identifier="a.b.f" optional><code>f</code></autoref>, '
        '<code>Unknown.x()</code>, <autoref identifier="a.b.f" optional><code>a.b.f()</code>'
        "</autoref>"
    )
