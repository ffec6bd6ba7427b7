"""Property-based input testing: edited bundled files load, or fail with one line naming the field.

Hypothesis edits the bundled scenario, study and learning-task files the way a
user slips: a key removed, renamed or retyped, a value out of range, a list
emptied, a mechanism tag swapped (or a ``key=value`` string of a study's
``set:`` list given a bad value). Each edited file must either load, or fail
with the file kind's own error (a ``ValueError``: never another exception, so
never a traceback) whose message is one line and names the field. Most inputs
are checked in this process: the loader (what ``morf-drake run/study/learn``
calls first), and, for an input the loader refuses, the command line's own
error path (``morf_drake.cli.main``: exit status 2, one ``morf-drake: error:``
line on stderr, the ``--out`` folder never created). A few fixed bad inputs
then go through a real ``morf-drake`` process (exit 2, no ``Traceback``).

At least :data:`EXAMPLES` inputs per file kind; each kind's count (tried,
loaded, refused) is printed. A study resolves its base scenario and its
conditions' scenarios through ``resolve_scenario_text``, which is a pure
function of its arguments and the bundled files: it is memoised here so that
an edit of a study's own keys costs what checking those keys costs.
"""

from __future__ import annotations

import contextlib
import io
import re
import subprocess
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from morf_drake.cli.main import EXIT_USAGE, main
from morf_drake.learning.task import LearningTaskError, load_task
from morf_drake.paths import reference_dir, scenarios_dir, studies_dir, tasks_dir
from morf_drake.scenario import ScenarioError, ScenarioWarning, load_scenario
from morf_drake.study import spec
from morf_drake.study.spec import (
    StudyError,
    load_learning_study,
    load_study,
    read_study_raw,
    study_kind,
)

#: Generated inputs per file kind (the acceptance asks for at least 200).
EXAMPLES = 200

#: Mechanism and other tags the bundled files use, and one that does not exist.
TAGS = ("!NoAdaptation", "!DualLearner", "!DualIntegralLearner", "!Afdc", "!HopfAfo", "!Bogus")
#: Replacement values of another type (plain YAML scalars, or a list / mapping).
RETYPED = ("text", "true", "3", "-2.5", "~", "[1, 2]", "{a: 1}")
#: Values outside most ranges (negative, zero, huge, not finite).
OUT_OF_RANGE = ("-1", "0", "-1e9", "1e9", ".nan", ".inf", "-.inf", "1000000", "-0.001")


def _bundled(folder: Path, skip=()) -> list[Path]:
    return sorted(p for p in folder.glob("*.yaml") if p.stem not in skip)


def _load_study_file(path: Path):
    """What ``morf-drake study FILE`` loads: a simulation study or a learning study."""
    if study_kind(read_study_raw(path)) == "learning":
        return load_learning_study(path)
    return load_study(path)


@dataclass(frozen=True)
class Kind:
    """One kind of input file: its bundled files, loader, error class and command."""

    name: str
    files: tuple[Path, ...]
    load: object
    error: type
    command: tuple[str, ...]


# The reference-policy scenario needs the reference material: left out without it.
_NEEDS_REFERENCE = () if reference_dir() is not None else ("morf_reference_policy",)
KINDS = {
    "scenario": Kind(
        "scenario",
        tuple(_bundled(scenarios_dir(), _NEEDS_REFERENCE)),
        load_scenario,
        ScenarioError,
        ("run",),
    ),
    "study": Kind(
        "study",
        tuple(_bundled(studies_dir(), skip=("_scoreboard",))),  # the scoreboard registry
        _load_study_file,
        StudyError,
        ("study", "--workers", "1", "--no-progress"),
    ),
    "task": Kind(
        "task",
        tuple(_bundled(tasks_dir())),
        load_task,
        LearningTaskError,
        ("learn", "--workers", "1", "--no-progress"),
    ),
}


# --------------------------------------------------------------------------- edits of YAML nodes

_RESOLVER = yaml.SafeLoader("")


def _scalar(text: str) -> yaml.Node:
    """The node of plain YAML ``text`` (a scalar, or a small flow list / mapping)."""
    return yaml.compose(text, Loader=yaml.CSafeLoader)


def _walk(node, path=()):
    """(path, node) of every node below ``node``; a path holds mapping keys and list indices."""
    yield path, node
    if isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            yield from _walk(v, (*path, k.value))
    elif isinstance(node, yaml.SequenceNode):
        for i, v in enumerate(node.value):
            yield from _walk(v, (*path, i))


@dataclass
class Edit:
    """What was changed: ``kind``, the ``path`` of the node and the names to expect."""

    kind: str
    path: tuple
    names: list[str] = field(default_factory=list)


def _names(path: tuple) -> list[str]:
    """The field names a message about ``path`` may use: its keys (the innermost first)."""
    return [str(p) for p in reversed(path) if isinstance(p, str)]


def _pick(draw, items):
    """One of ``items``, drawn by index (a failure report shows the index, not the node)."""
    return items[draw(st.integers(0, len(items) - 1))]


def edit_document(draw, root) -> Edit:
    """Apply one drawn edit to the composed document ``root`` (in place)."""
    nodes = list(_walk(root))
    mappings = [(p, n) for p, n in nodes if isinstance(n, yaml.MappingNode) and n.value]
    lists = [(p, n) for p, n in nodes if isinstance(n, yaml.SequenceNode) and n.value]
    numbers = [
        (p, n)
        for p, n in nodes
        if isinstance(n, yaml.ScalarNode) and n.tag.endswith((":int", ":float"))
    ]
    settings_ = [
        (p, n)
        for p, n in nodes
        if isinstance(n, yaml.ScalarNode) and n.tag.endswith(":str") and "=" in n.value
    ]
    tagged = [(p, n) for p, n in nodes if n.tag.startswith("!")]
    choices = ["remove", "rename", "retype"]
    choices += ["out_of_range"] * bool(numbers) + ["empty_list"] * bool(lists)
    choices += ["swap_tag"] * bool(tagged) + ["bad_setting"] * bool(settings_)
    kind = draw(st.sampled_from(choices))
    if kind in ("remove", "rename", "retype"):
        path, node = _pick(draw, mappings)
        i = draw(st.integers(0, len(node.value) - 1))
        key, value = node.value[i]
        where = (*path, key.value)
        if kind == "remove":
            del node.value[i]
            return Edit(kind, where, _names(path) or [key.value])
        if kind == "rename":
            new = draw(st.sampled_from([key.value + "s", key.value[:-1] or "x", "X" + key.value]))
            node.value[i] = (_scalar(new), value)
            return Edit(kind, where, [new])
        node.value[i] = (key, _scalar(draw(st.sampled_from(RETYPED))))
        return Edit(kind, where, _names(where))
    if kind == "out_of_range":
        path, node = _pick(draw, numbers)
        text = draw(st.sampled_from(OUT_OF_RANGE))
        node.value, node.tag = text, _RESOLVER.resolve(yaml.ScalarNode, text, (True, False))
        return Edit(kind, path, _names(path))
    if kind == "empty_list":
        path, node = _pick(draw, lists)
        node.value = []
        node.flow_style = True
        return Edit(kind, path, _names(path))
    if kind == "swap_tag":
        path, node = _pick(draw, tagged)
        new = draw(st.sampled_from([t for t in TAGS if t != node.tag]))
        old, node.tag = node.tag, new
        return Edit(kind, path, [*_names(path), new.lstrip("!"), old.lstrip("!")])
    path, node = _pick(draw, settings_)
    key = node.value.split("=", 1)[0]
    node.value = f"{key}={draw(st.sampled_from(OUT_OF_RANGE + RETYPED[:1]))}"
    return Edit(kind, path, [key, key.rsplit(".", 1)[-1], *_names(path)])


# --------------------------------------------------------------------------- the checks


@dataclass
class Tally:
    tried: int = 0
    loaded: int = 0
    refused: int = 0


TALLY = {name: Tally() for name in KINDS}


def _run_cli(argv: list[str]) -> tuple[int, str, str]:
    """``morf_drake.cli.main(argv)`` in this process: (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(argv)
    return rc, out.getvalue(), err.getvalue()


def document_keys(root) -> set[str]:
    """Every mapping key of a composed document."""
    return {
        k.value
        for _, n in _walk(root)
        if isinstance(n, yaml.MappingNode)
        for k, _ in n.value
        if isinstance(k.value, str)
    }


def check_edited(kind: Kind, path: Path, edit: Edit, out: Path, keys: set[str]) -> None:
    """The edited file at ``path`` loads, or is refused with one line naming the field.

    The field named is the edited one, or another key of the file (a removed
    robot name makes the file's joint names the wrong ones: the message names
    the joints): ``keys``, the file's keys before the edit.
    """
    TALLY[kind.name].tried += 1
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ScenarioWarning)
            kind.load(path)
    except kind.error as e:
        message = str(e)
    else:
        TALLY[kind.name].loaded += 1
        return
    TALLY[kind.name].refused += 1
    what = f"{edit.kind} at {'.'.join(map(str, edit.path))}"
    assert message.strip(), f"{what}: an empty message"
    assert "\n" not in message.strip(), f"{what}: not one line: {message!r}"
    named = [n for n in edit.names if n in message]
    named += [
        k for k in keys if re.search(rf"(^|[^A-Za-z_]){re.escape(k)}([^A-Za-z_]|$)", message)
    ]
    assert named, f"{what}: names no field of the file ({edit.names}): {message!r}"
    # The command line's own error path: exit 2, one line, nothing written.
    rc, stdout, stderr = _run_cli(
        [kind.command[0], str(path), "--out", str(out), *kind.command[1:]]
    )
    lines = stderr.strip().splitlines()
    assert rc == EXIT_USAGE, f"{what}: exit {rc}\n{stderr}"
    assert len(lines) == 1 and lines[0].startswith("morf-drake: error: "), f"{what}: {stderr!r}"
    assert "Traceback" not in stderr and not stdout.strip(), what
    assert not out.exists(), f"{what}: {out} was created"


@pytest.fixture(scope="module")
def memoised_scenarios():
    """``spec.resolve_scenario_text`` memoised (pure: its arguments and the bundled files)."""
    real = spec.resolve_scenario_text
    cache: dict = {}

    def resolve(name, text, overrides, source, folder):
        key = (name, text, tuple(overrides), source, folder)
        if key not in cache:
            cache[key] = real(name, text, overrides, source, folder)
        return cache[key]

    mp = pytest.MonkeyPatch()
    mp.setattr(spec, "resolve_scenario_text", resolve)
    yield
    mp.undo()


@pytest.fixture(scope="module")
def documents():
    """Each bundled file's composed YAML document, by path."""
    return {p: p.read_text() for kind in KINDS.values() for p in kind.files}


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    return tmp_path_factory.mktemp("edited")


@pytest.mark.parametrize("name", sorted(KINDS))
def test_every_bundled_file_loads_unedited(name):
    kind = KINDS[name]
    assert len(kind.files) >= 3, kind.files
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ScenarioWarning)
        for path in kind.files:
            kind.load(path)


@pytest.mark.parametrize("name", sorted(KINDS))
def test_edited_files_load_or_fail_with_one_line_naming_the_field(
    name, documents, scratch, memoised_scenarios, record_property
):
    kind = KINDS[name]
    folder = scratch / name
    folder.mkdir()

    @settings(
        max_examples=EXAMPLES,
        deadline=None,
        database=None,
        derandomize=True,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    )
    @given(st.data())
    def check(data):
        original = data.draw(st.sampled_from(kind.files))
        root = yaml.compose(documents[original], Loader=yaml.CSafeLoader)
        keys = document_keys(root)
        edit = edit_document(data.draw, root)
        # Beside the bundled files' names (a study names its scenario, a file its folder).
        path = folder / original.name
        path.write_text(yaml.serialize(root, Dumper=yaml.CSafeDumper))
        check_edited(kind, path, edit, folder / "out", keys)

    TALLY[name] = Tally()
    check()
    t = TALLY[name]
    # Shown at the end of the pytest run (tests/conftest.py), with or without xdist.
    record_property(
        "summary_line",
        f"property-based input test, {name} files: {t.tried} edited inputs tried, "
        f"{t.loaded} loaded, {t.refused} refused with one line naming the field",
    )
    assert t.tried >= EXAMPLES
    assert t.refused >= EXAMPLES // 4  # the edits do reach the checks


#: Fixed bad inputs for a real ``morf-drake`` process, one per command.
PROCESS_CASES = [
    ("run", "quickstart.yaml", scenarios_dir(), ("duration: 30.0", "duration: -3"), "duration"),
    (
        "study",
        "e3_dil_convergence.yaml",
        studies_dir(),
        ("seeds: 1", "seeds: []"),
        "seeds",
    ),
    (
        "learn",
        "base_walking.yaml",
        tasks_dir(),
        ("iterations: 100", "iterations: -4"),
        "iterations",
    ),
]


@pytest.mark.parametrize(("command", "name", "folder", "change", "field_name"), PROCESS_CASES)
def test_a_bad_file_through_the_real_command_exits_2_without_a_traceback(
    tmp_path, command, name, folder, change, field_name
):
    text = (folder / name).read_text()
    old, new = change
    assert old in text, (name, old)
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "morf_drake.cli", command, str(path), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == EXIT_USAGE, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("morf-drake: error: "), proc.stderr
    assert field_name in lines[0] and "Traceback" not in proc.stderr
    assert not out.exists()
