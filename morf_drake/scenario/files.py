"""Scenario files: bundled names, paths, reading, ``--set`` overrides and writing.

Reading a file checks every key and type against the schema first
(:mod:`morf_drake.typed_yaml`), so that an unknown key, a duplicate key or a
wrong type is reported with its dotted path and the file's name; then every
value is range-checked (:func:`~morf_drake.scenario.checks.validate_scenario`).
:func:`dump_scenario` writes the resolved scenario, which reruns the same run.
"""

import copy
import functools
import typing
from pathlib import Path

import yaml
from pydrake.multibody.plant import MultibodyPlantConfig

from morf_drake import typed_yaml
from morf_drake.paths import (
    bundled_names,
    bundled_yaml,
    display_name,
    reference_dir,
    scenarios_dir,
)
from morf_drake.robots.registry import ROBOTS, own_plant_config
from morf_drake.scenario.checks import resolve_defaults, validate_scenario
from morf_drake.scenario.schema import (
    ADAPTATIONS,
    RobotConfig,
    Scenario,
    ScenarioError,
    learner_fields,
    mechanism_tag,
)
from morf_drake.typed_yaml import RUNTIME_FIELDS

# --------------------------------------------------------------------------- the typed-YAML layer


def parse_scenario_yaml(text: str, source: str, what: str = "not valid YAML"):
    """Raw data of one YAML document (None if empty); problems raise :class:`ScenarioError`."""
    return typed_yaml.parse_yaml(text, source, what, error=ScenarioError)


def split_dotted_key(key: str, source: str = "") -> list:
    """``a.b[1].c`` → ``["a", "b", 1, "c"]``; a malformed key raises :class:`ScenarioError`."""
    return typed_yaml.split_dotted_key(key, source, error=ScenarioError)


#: The old spellings of a mechanism, before it was a tagged union.
_OLD_MECHANISMS = ("none", "dl", "dil", "afdc", "hopf")


def _old_adaptation_hint(raw: dict, source: str) -> str:
    """The new-style text for an old flat ``adaptation: {mechanism: dil, ...}`` mapping."""
    names = {"none": "NoAdaptation", "dl": "DualLearner", "dil": "DualIntegralLearner"}
    names.update({"afdc": "Afdc", "hopf": "HopfAfo"})
    mech = str(raw.get("mechanism", "none"))
    tag = names.get(mech, "DualIntegralLearner")
    own = {"NoAdaptation": (), "HopfAfo": (), "Afdc": ("phase_shift",)}.get(tag, learner_fields())
    moved = {
        "feedback_joints": "joints",
        "error": "form",
        "forward_model_delay": "forward_model_delay",
        "forward_model_gain": "forward_model_gain",
        "error_filter": "filter",
    }
    inner = {k: v for k, v in raw.items() if k in own and v != -1}
    te = {moved[k]: v for k, v in raw.items() if k in moved and v != -1}

    def flow(d: dict) -> str:
        return yaml.safe_dump(d, default_flow_style=True, width=10_000).strip()

    value = f"!{tag} {flow(inner) if inner else '{}'}"
    if "--set" in source:
        text = f"--set 'controller.adaptation={value}'"
        if te:
            text += f" --set 'controller.tracking_error={flow(te)}'"
        return text
    text = f"adaptation: {value}"
    if te:
        text += f" and tracking_error: {flow(te)} under controller"
    return text


def _old_forms(raw, schema, path: str, source: str) -> None:
    """Name the new form for an adaptation written the old way (a string or a flat mapping)."""
    if typing.get_args(schema) == ADAPTATIONS and isinstance(raw, str):
        if raw.lower() not in _OLD_MECHANISMS:
            return
        hint = _old_adaptation_hint({"mechanism": raw.lower()}, source)
        raise ScenarioError(
            f"{source}: '{path}' is a tagged mechanism now; write {hint}", field=path
        )
    if (
        isinstance(raw, dict)
        and path.endswith("adaptation")
        and schema in ADAPTATIONS
        and "mechanism" in raw
    ):
        raise ScenarioError(
            f"{source}: '{path}' uses the old flat form (mechanism: "
            f"{raw['mechanism']}); write {_old_adaptation_hint(raw, source)}",
            field=path,
        )


def check_scenario_keys(raw, source: str, current: Scenario | None = None):
    """Check raw scenario data against the schema (:func:`morf_drake.typed_yaml.check_keys`)."""
    return typed_yaml.check_keys(
        raw, Scenario, "", source, current, error=ScenarioError, hook=_old_forms
    )


def _from_text(text: str, source: str) -> Scenario:
    """The checked Scenario of ``text`` (a fresh copy: callers may edit it).

    Reading is a pure function of the text and its source label (the robots'
    own plant settings are fixed in the registry), and a study or a sweep
    reads the same few texts again and again, so the last texts read are
    kept (:func:`_read_text`); a text that fails is read, and fails, anew.
    """
    return copy.deepcopy(_read_text(text, source))


@functools.lru_cache(maxsize=64)
def _read_text(text: str, source: str) -> Scenario:
    raw = parse_scenario_yaml(text, source)
    if raw is None:
        raise ScenarioError(
            f"{source}: the scenario file is empty; give at least the robot, e.g. "
            "`robot: {name: morf}` (or `{}` to run every default)"
        )
    if not isinstance(raw, dict):
        raise ScenarioError(f"{source}: the document root must be a mapping, got {raw!r}")
    raw = check_scenario_keys(raw, source, Scenario())
    _complete_plant(raw)
    return typed_yaml.load_typed(raw, Scenario, source, error=ScenarioError)


def _complete_plant(raw: dict) -> None:
    """Fill a file's ``robot.plant`` mapping with the robot's own values for the keys it omits.

    Without this, ``yaml_load_typed`` would start ``robot.plant`` from Drake's
    ``MultibodyPlantConfig()`` (1 ms, hydroelastic contact), not from the
    robot's own configuration. An unknown robot name is left to the checks.
    """
    robot = raw.get("robot")
    if not isinstance(robot, dict) or not isinstance(robot.get("plant"), dict):
        return
    name = robot.get("name", RobotConfig().name)
    if name not in ROBOTS:
        return
    own = typed_yaml.raw_of(own_plant_config(name), MultibodyPlantConfig)
    robot["plant"] = {**own, **robot["plant"]}


def _with_own_plant(scenario: Scenario, key: str) -> Scenario:
    """``scenario`` with ``robot.plant`` set to the robot's own, when ``key`` edits an unset one.

    So that ``--set robot.plant.X=v`` changes X only and keeps every other
    field of the robot's own plant configuration (not Drake's defaults).
    """
    edits_plant = key == "robot.plant" or key.startswith(("robot.plant.", "robot.plant["))
    if not edits_plant or scenario.robot.plant is not None or scenario.robot.name not in ROBOTS:
        return scenario
    scenario = copy.deepcopy(scenario)
    scenario.robot.plant = own_plant_config(scenario.robot.name)
    return scenario


# --------------------------------------------------------------------------- reading


def resolve_scenario_path(name: str | Path) -> Path:
    """A path as given, or the name of a bundled scenario (with or without .yaml)."""
    p = Path(name)
    if p.is_file():
        return p
    bundled = bundled_yaml(name, scenarios_dir())
    if bundled is not None:
        return bundled
    if p.is_dir():
        raise ScenarioError(f"scenario file {name} is a folder, not a YAML file")
    raise ScenarioError(
        f"scenario file not found: {name} (not a file, nor a bundled scenario: "
        f"{', '.join(bundled_names(scenarios_dir()))})"
    )


def scenario_description(path: str | Path) -> str:
    """The first line of a scenario file's ``description`` (read without checking the rest)."""
    path = resolve_scenario_path(path)
    raw = parse_scenario_yaml(path.read_text(), display_name(path))
    text = str(raw.get("description", "")) if isinstance(raw, dict) else ""
    lines = text.strip().splitlines()
    return lines[0] if lines else ""


def _apply_override(item: str, label: str, scenario: Scenario) -> tuple[str, Scenario]:
    """One ``dotted.key=value`` loaded on top of ``scenario``: (key, new scenario).

    An override of ``robot.plant`` or one of its fields edits the robot's own
    plant configuration when the scenario has none yet (:func:`_with_own_plant`).
    """
    scenario = _with_own_plant(scenario, item.split("=", 1)[0].strip())
    return typed_yaml.apply_dotted_override(
        scenario, item, label, schema=Scenario, error=ScenarioError, hook=_old_forms
    )


def apply_overrides(scenario: Scenario, overrides: list[str], source: str = "--set") -> Scenario:
    """``dotted.key=value`` overrides loaded with ``yaml_load_typed`` on top of ``scenario``.

    Values are YAML; a list replaces the whole list; a dotted key or an
    untagged mapping under a tagged union (``controller.adaptation.bias=0.05``,
    ``controller.adaptation={bias: 0.05}``) edits the current mechanism; a
    tagged value (``controller.adaptation=!DualLearner {bias: 0.05}``)
    replaces it whole: the fields given plus the tag's defaults, whether or
    not the tag is the current mechanism's.
    """
    for item in overrides:
        _key, scenario = _apply_override(item, f"{source} {item}", scenario)
    return scenario


def _source_of(field_name: str | None, path: str, overrides: list[tuple[str, str]]) -> str:
    """Which input set ``field_name``: the last override whose key covers it, else the file."""
    if field_name:
        for label, key in reversed(overrides):
            if field_name == key or field_name.startswith((key + ".", key + "[")):
                return f"{path}: {label}"
    return path


def load_scenario(
    path: str | Path,
    overrides: list[str] | None = None,
    *,
    duration: float | None = None,
    overrides_dir: str | Path | None = None,
) -> Scenario:
    """Read a scenario file (or a bundled scenario's name), apply overrides, check it.

    ``overrides``: ``dotted.key=value`` strings (``--set``); ``duration``: a
    run length that replaces the file's (``--duration``). Errors name the
    dotted field, the file (a bundled one as ``NAME (bundled)``), and the
    override that set the field.

    Relative policy paths: one written in the file is taken from the file's
    folder; one an override sets (``controller.policy.file``,
    ``perturbations.policy_swaps[i].file``) from ``overrides_dir``, by
    default the working directory, where the command line was typed (never
    from a bundled scenario's folder inside the package).
    """
    path = resolve_scenario_path(path)
    source = display_name(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(f"{source}: cannot read the scenario file: {e}") from None
    scenario = _from_text(text, source)
    applied: list[tuple[str, str]] = []
    for item in overrides or []:
        label = f"--set {item}"
        before = _policy_files(scenario)
        key, scenario = _apply_override(item, f"{source}: {label}", scenario)
        _anchor_policy_files(scenario, before, overrides_dir)
        applied.append((label, key))
    if duration is not None:
        scenario.duration = duration
        applied.append((f"--duration {duration}", "duration"))
    scenario.base_dir = str(path.resolve().parent)
    scenario.source = source
    try:
        validate_scenario(scenario)
    except ScenarioError as e:
        where = _source_of(e.field, source, applied)
        raise ScenarioError(f"{where}: {e}", field=e.field) from None
    return scenario


def _policy_files(scenario: Scenario) -> list[str]:
    """The policy file entries: ``controller.policy.file``, then each swap's ``file``."""
    return [scenario.controller.policy.file] + [
        sw.file for sw in scenario.perturbations.policy_swaps
    ]


def _anchor(text: str, folder: Path) -> str:
    """A relative policy path as an absolute one from ``folder`` (others as they are)."""
    if not text or text.startswith("reference:"):
        return text
    p = Path(text).expanduser()
    return str(p if p.is_absolute() else folder / p)


def _anchor_policy_files(scenario: Scenario, before: list[str], folder) -> None:
    """Make the policy paths an override just set absolute, from ``folder`` (default: cwd)."""
    base = Path(folder) if folder is not None else Path.cwd()
    after = _policy_files(scenario)
    if after[0] != before[0]:
        scenario.controller.policy.file = _anchor(after[0], base)
    for i, sw in enumerate(scenario.perturbations.policy_swaps):
        old = before[i + 1] if i + 1 < len(before) else None
        if sw.file != old:
            sw.file = _anchor(sw.file, base)


def scenario_from_yaml(text: str, base_dir: str = "") -> Scenario:
    """Parse and check scenario YAML text (for tests and notebooks)."""
    scenario = _from_text(text, "<string>")
    scenario.base_dir = base_dir
    try:
        validate_scenario(scenario)
    except ScenarioError as e:
        raise ScenarioError(f"<string>: {e}", field=e.field) from None
    return scenario


def dump_scenario(scenario: Scenario, filename: str | Path | None = None) -> str:
    """Write the resolved scenario: every field (the course fields only when set), every
    default as the value used.

    Reading the text back gives :func:`resolve_defaults` of ``scenario``
    exactly, so the file reruns the same run.
    """
    data = resolve_defaults(scenario)
    data.base_dir = data.source = ""
    raw = typed_yaml.raw_of(data, Scenario)
    for name in RUNTIME_FIELDS:
        raw.pop(name, None)
    adaptation = raw["controller"]["adaptation"]
    adaptation.setdefault("_tag", mechanism_tag(data.controller.adaptation))
    policy_file = scenario.controller.policy.file
    if policy_file and scenario.base_dir and not policy_file.startswith("reference:"):
        raw["controller"]["policy"]["file"] = str(resolve_policy_path(scenario))
    for i, sw in enumerate(scenario.perturbations.policy_swaps):
        if sw.file and scenario.base_dir and not sw.file.startswith("reference:"):
            path = resolve_policy_path(scenario, sw.file)
            raw["perturbations"]["policy_swaps"][i]["file"] = str(path)
    # The course fields are written only when set: a scenario without them
    # dumps (and so reruns and checksums) exactly as before they existed.
    for owner, key, unset in (
        (raw, "environments", []),
        (raw, "module_sensing", False),
        (raw["perturbations"], "servo_slowdowns", []),
    ):
        if owner.get(key) == unset:
            owner.pop(key)
    text = typed_yaml.dump_raw(raw)
    if filename is not None:
        Path(filename).write_text(text)
    return text


def resolve_policy_path(scenario: Scenario, text: str | None = None) -> Path:
    """The policy file path (``controller.policy.file``, or ``text``: another policy entry).

    ``reference:REL`` names a file inside the reference material folder
    (:func:`morf_drake.paths.reference_dir`); other relative paths are taken
    from the scenario file's folder.
    """
    if text is None:
        text = scenario.controller.policy.file
    if text.startswith("reference:"):
        ref = reference_dir()
        rel = text[len("reference:") :]
        return (ref / rel) if ref is not None else Path("<reference folder absent>") / rel
    p = Path(text).expanduser()
    if not p.is_absolute() and scenario.base_dir:
        p = Path(scenario.base_dir) / p
    return p
