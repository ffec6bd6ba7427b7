"""The typed-YAML layer on a schema of its own: key walker, tags, duplicates, dotted overrides."""

import ast
import re
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml
from pydrake.common.yaml import yaml_load_data

from morf_drake import typed_yaml
from morf_drake.paths import scenarios_dir, studies_dir, tasks_dir
from morf_drake.typed_yaml import (
    TypedYamlError,
    apply_dotted_overrides,
    check_keys,
    dump_raw,
    load_typed,
    parse_yaml,
    split_dotted_key,
)


@dataclass
class Slow:
    rate: float = 1.0


@dataclass
class Fast:
    rate: float = 5.0
    burst: int = 2


@dataclass
class Step:
    time: float = 0.0
    value: float = 1.0


@dataclass
class Doc:
    name: str = "a"
    count: int = 1
    steps: list[Step] = field(default_factory=list)
    tags: list[str] = field(default_factory=list)
    mode: Slow | Fast = field(default_factory=Slow)
    limit: float | None = None
    base_dir: str = ""


def _load(text: str, current: Doc | None = None) -> Doc:
    raw = parse_yaml(text, "f.yaml")
    raw = check_keys(raw, Doc, "", "f.yaml", current or Doc())
    return load_typed(raw, Doc, "f.yaml")


def test_a_file_is_checked_key_by_key_and_typed():
    doc = _load("name: b\nsteps: [{time: 1e-3}]\nmode: !Fast {burst: 4}\nlimit: 2\n")
    assert doc == Doc(name="b", steps=[Step(time=0.001)], mode=Fast(burst=4), limit=2.0)


@pytest.mark.parametrize(
    "text, message, dotted",
    [
        ("nmae: b\n", "unknown key 'nmae'; allowed keys here: name, count, steps", "nmae"),
        ("count: 1.5\n", "'count' must be an integer, got 1.5", "count"),
        ("steps: [{time: x}]\n", "'steps[0].time' must be a number, got 'x'", "steps[0].time"),
        ("mode: !Medium {}\n", "unknown tag !Medium; allowed: !Slow, !Fast", "mode"),
        ("mode: !Slow {burst: 1}\n", "unknown key 'mode.burst' of !Slow", "mode.burst"),
        ("steps: !Step []\n", "the tag !Step needs a mapping", None),
        ("name: a\nname: b\n", "duplicate key 'name' (lines 1 and 2); keep one", "name"),
        ("base_dir: x\n", "unknown key 'base_dir'", "base_dir"),
        ("mode: null\n", "'mode' must not be null", "mode"),
    ],
)
def test_each_mistake_names_the_file_and_the_dotted_key(text, message, dotted):
    with pytest.raises(TypedYamlError, match=re.escape(message)) as info:
        _load(text)
    assert str(info.value).startswith("f.yaml: ")
    assert info.value.field == dotted


def test_an_untagged_union_mapping_edits_the_current_type():
    doc = _load("mode: {burst: 7}\n", Doc(mode=Fast(rate=3.0)))
    assert doc.mode == Fast(rate=5.0, burst=7)  # typed on top of the defaults given (Doc())
    raw = check_keys({"mode": {"burst": 7}}, Doc, "", "f", Doc(mode=Fast()))
    assert raw["mode"]["_tag"] == "!Fast"
    assert "!Fast" in dump_raw(raw)


def test_dotted_keys_split_into_names_and_indices():
    assert split_dotted_key("a.b[1][2].c") == ["a", "b", 1, 2, "c"]
    with pytest.raises(TypedYamlError, match=r"'a\.\.b' is not a dotted key \(e\.g\. x\.y\)"):
        split_dotted_key("a..b", example="x.y")


def test_overrides_on_a_typed_object():
    doc = Doc(steps=[Step(), Step(time=2.0)], mode=Fast(burst=3), base_dir="/d")
    out = apply_dotted_overrides(
        doc,
        ["count=4", "steps[1].value=9", "mode.rate=6", "tags=[x, y]"],
        "--set",
    )
    assert out == Doc(
        count=4,
        steps=[Step(), Step(time=2.0, value=9.0)],
        mode=Fast(rate=6.0, burst=3),
        tags=["x", "y"],
        base_dir="/d",
    )
    assert doc.count == 1  # the object given is not changed
    # A tagged value replaces the union member whole, even with the same tag.
    assert apply_dotted_overrides(doc, ["mode=!Fast {rate: 1}"], "--set").mode == Fast(rate=1.0)
    assert apply_dotted_overrides(doc, ["mode={rate: 1}"], "--set").mode == Fast(1.0, 3)


@pytest.mark.parametrize(
    "item, message",
    [
        ("count", "--set count: expected dotted.key=value, got 'count'"),
        ("steps[2].value=1", "'steps[2]' does not exist; the list has 2 item(s)"),
        ("name[0]=1", "'name' is not a list"),
        ("steps[0].size=1", "unknown key 'steps[0].size'"),
        ("count=[1", "--set count=[1: the value is not valid YAML: line 1"),
    ],
)
def test_override_mistakes_name_the_override(item, message):
    with pytest.raises(TypedYamlError, match=re.escape(message)):
        apply_dotted_overrides(Doc(steps=[Step(), Step()]), [item], "--set")


def test_overrides_on_plain_data_as_a_study_file_takes_them():
    raw = {
        "axes": [{"key": "controller.phi0", "values": [0.1]}],
        "conditions": [{"name": "NA"}, {"name": "DIL", "set": []}],
    }
    apply_dotted_overrides(
        raw,
        [
            "seeds=2",
            "base.duration=20",
            "axes[0].values=[0.2, 0.3]",
            "conditions[1].set=[controller.adaptation.bias=0.05]",
        ],
        "s.yaml (--set)",
    )
    assert raw == {
        "axes": [{"key": "controller.phi0", "values": [0.2, 0.3]}],
        "conditions": [
            {"name": "NA"},
            {"name": "DIL", "set": ["controller.adaptation.bias=0.05"]},
        ],
        "seeds": 2,
        "base": {"duration": 20},
    }
    with pytest.raises(TypedYamlError, match=r"'axes\[3\]' does not exist; the list has 1"):
        apply_dotted_overrides(raw, ["axes[3].key=x"], "s.yaml")
    with pytest.raises(TypedYamlError, match="'seeds.x' does not name a field"):
        apply_dotted_overrides(raw, ["seeds.x=1"], "s.yaml")


def test_the_layer_is_a_leaf():
    tree = ast.parse(Path(typed_yaml.__file__).read_text())
    imported = {
        alias.name.split(".")[0]
        for node in ast.walk(tree)
        if isinstance(node, ast.Import)
        for alias in node.names
    }
    imported |= {
        node.module.split(".")[0]
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom) and node.module
    }
    assert "morf_drake" not in imported
    assert imported <= {"copy", "dataclasses", "re", "typing", "collections", "yaml", "pydrake"}


class PlainError(ValueError):
    """A file kind's error that takes the message alone."""


def test_a_file_kind_raises_its_own_error_class():
    with pytest.raises(PlainError, match="f.yaml: unknown key 'nmae'") as info:
        check_keys({"nmae": 1}, Doc, "", "f.yaml", error=PlainError)
    assert info.value.field == "nmae"
    with pytest.raises(PlainError, match="duplicate key"):
        parse_yaml("a: 1\na: 2\n", "f.yaml", error=PlainError)


def test_the_fast_dumper_gives_drakes_loader_the_same_data_as_the_file_dumper():
    """Every bundled scenario, task and study base reads the same through either dumper."""
    files = [
        *sorted(scenarios_dir().glob("*.yaml")),
        *sorted(tasks_dir().glob("*.yaml")),
        *sorted(studies_dir().glob("*.yaml")),
    ]
    assert len(files) > 40
    for path in files:
        raw = parse_yaml(path.read_text(), path.name)
        raw["_extra"] = {"_tag": "!Tagged", "x": [1.0e-3, None, "ä", {"k": True}]}
        fast = yaml.dump(raw, Dumper=typed_yaml.FastTaggedDumper, sort_keys=False)
        assert yaml_load_data(fast, private=True) == yaml_load_data(dump_raw(raw), private=True), (
            path.name
        )


def test_raw_data_merged_directly_gives_the_object_the_text_round_trip_gives(monkeypatch):
    """load_typed hands raw data to Drake's merge; the object equals the one from the text.

    Every bundled scenario, learning task and study (simulation and learning)
    is loaded both ways and compared field by field (``repr``: NaN equals NaN).
    """
    from morf_drake.learning.task import load_task
    from morf_drake.scenario import load_scenario
    from morf_drake.study.spec import load_learning_study, load_study, read_study_raw, study_kind

    if typed_yaml._DIRECT_MERGE is None:
        pytest.skip("this Drake has no _merge_yaml_dict_into_target: the text is used")

    def load_all():
        out = {}
        for path in sorted(scenarios_dir().glob("*.yaml")):
            out[path.name] = repr(load_scenario(path))
        for path in sorted(tasks_dir().glob("*.yaml")):
            out[path.name] = repr(load_task(path))
        for path in sorted(studies_dir().glob("*.yaml")):
            if path.name.startswith("_"):
                continue
            learning = study_kind(read_study_raw(path)) == "learning"
            load = load_learning_study if learning else load_study
            out[path.name] = repr(load(path))
        return out

    direct = load_all()
    monkeypatch.setattr(typed_yaml, "_DIRECT_MERGE", None)
    assert load_all() == direct
    assert len(direct) > 40
    # The data is copied: editing the loaded object leaves the caller's raw data alone.
    raw = {"items": [1.0, 2.0]}

    @dataclass
    class Holder:
        items: list[float] = field(default_factory=list)

    monkeypatch.undo()
    held = load_typed(raw, Holder, "h.yaml")
    held.items.append(3.0)
    assert raw == {"items": [1.0, 2.0]}
