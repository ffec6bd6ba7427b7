"""Reference pages generated from the code: the scenario schema and the command line.

``python -m morf_drake.docs_gen [DOCS_DIR]`` writes ``scenario_reference.md``
(every field of :class:`morf_drake.scenario.Scenario` with its type and
default read from the dataclasses, and its unit, allowed range and meaning
from :data:`FIELD_DOCS`) and ``cli_reference.md`` (every subcommand and
option of :func:`morf_drake.cli.make_parser`). ``tests/docs`` checks that the
committed pages equal what this module generates, that :data:`FIELD_DOCS`
covers exactly the schema's fields, and that each numeric range stated here
is the one ``validate_scenario`` enforces.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import typing
from dataclasses import dataclass
from pathlib import Path

from morf_drake import scenario as schema

#: Tagged-union variants are keyed ``controller.adaptation!Tag.field``.
UNION_KEY = "controller.adaptation"


@dataclass(frozen=True)
class FieldDoc:
    """What the dataclasses do not say about a scenario field.

    ``unit``: physical unit ("" for none). ``bounds``: (low, high, low_open,
    high_open) of a numeric range ``validate_scenario`` checks the same for
    every robot (None where a side is not fixed); ``allowed``: the range or
    choices in words when they depend on the robot or on other fields.
    ``doc``: one line of meaning.
    """

    unit: str
    doc: str
    bounds: tuple | None = None
    allowed: str = ""

    def range_text(self) -> str:
        if self.bounds is None:
            return self.allowed
        lo, hi, lo_open, hi_open = self.bounds
        text = (
            f"{'(' if lo_open else '['}{_num(lo, '-∞')}, {_num(hi, '∞')}{')' if hi_open else ']'}"
        )
        return f"{text}; {self.allowed}" if self.allowed else text


def _num(x, infinite: str) -> str:
    if x is None or (isinstance(x, float) and math.isinf(x)):
        return infinite
    if isinstance(x, int):
        return str(x)
    if x == schema.CONTROL_PERIOD:
        return "1/60"
    if x == math.pi:
        return "π"
    if x == -math.pi:
        return "−π"
    return f"{x:g}"


_PI = math.pi
_SERVO_RANGE = "the servos' supply range: MORF 10–16, sled legs 10–14.8, GummiArm 10–12"
_PHI_MIN = FieldDoc(
    "rad/step", "lower φ clamp", (0.0, _PI, True, True), "below phi_max; phi0 within them"
)
_PHI_MAX = FieldDoc("rad/step", "upper φ clamp", (0.0, _PI, True, True))

#: Unit, range and meaning of every scenario field, by dotted key.
FIELD_DOCS: dict[str, FieldDoc] = {
    "description": FieldDoc("", "one line shown by `morf-drake list` and in figures"),
    "duration": FieldDoc("s", "simulated time", (0.0, schema.MAX_DURATION, True, False)),
    "seed": FieldDoc(
        "", "seeds every stochastic part (sensor noise)", (0, 2**31 - 1, False, False)
    ),
    "robot.name": FieldDoc("", "which robot", allowed=" | ".join(schema.ROBOTS)),
    "robot.time_step": FieldDoc(
        "s",
        "plant step; null: the robot's measured one (MORF 0.004)",
        (schema.MIN_TIME_STEP, schema.CONTROL_PERIOD, False, False),
    ),
    "robot.total_mass": FieldDoc(
        "kg",
        "MORF: the whole robot (null: 4.2); sled legs: the body (null: 1.0 / 2.5)",
        allowed="MORF [2, 20], sled legs [0.1, 20]; not for the GummiArm",
    ),
    "robot.friction": FieldDoc(
        "",
        "Coulomb μ of MORF's ground, or of a sled leg's skid on the floor",
        allowed="MORF [0, 10] (0: frictionless), sled legs (0, 2); not for the GummiArm",
    ),
    "robot.supply_voltage": FieldDoc(
        "V",
        "nominal servo supply; null: MORF 14.8, sled legs 12, GummiArm 12",
        allowed=_SERVO_RANGE,
    ),
    "robot.on_stand": FieldDoc("", "body held in the air, legs free"),
    "robot.middle_legs_lifted": FieldDoc("", "MORF-D: the middle legs lifted"),
    "robot.terrain": FieldDoc("", "the ground", allowed=" | ".join(schema.TERRAINS)),
    "controller.pattern": FieldDoc(
        "",
        "cpg: the robot's CPG gait (morf_drake.gaits); cpg_rbf: RBF premotor + motor layer",
        allowed=" | ".join(schema.PATTERNS),
    ),
    "controller.phi0": FieldDoc(
        "rad/step",
        "initial φ (f ≈ φ·60/2π Hz)",
        (0.0, _PI, True, True),
        "and within the adaptation's phi_min..phi_max",
    ),
    "controller.alpha": FieldDoc(
        "", "SO(2) α: the oscillation dies out for α ≤ 1", (1.0, 2.0, True, False)
    ),
    "controller.warmup_steps": FieldDoc(
        "steps", "CPG steps run before t = 0 (SO(2) mechanisms only)", (0, 100_000, False, False)
    ),
    "controller.hold_time": FieldDoc(
        "s", "the body is held fixed for this long at the start", (0.0, 3600.0, False, False)
    ),
    "controller.policy.file": FieldDoc(
        "",
        "project policy or reference JSON; relative to the scenario file, "
        "or reference:REL inside the reference folder; empty: the designed gait",
    ),
    "controller.policy.encoding": FieldDoc(
        "", "weight sharing across legs", allowed=" | ".join(schema.ENCODINGS)
    ),
    "controller.policy.kernels": FieldDoc("", "RBF kernels H", (2, 200, False, False)),
    "controller.policy.sigma2": FieldDoc("", "RBF width σ²", (0.0, 1.0, True, False)),
    "controller.policy.skip_if_missing": FieldDoc(
        "", "an absent policy file skips the run (exit status 3) instead of failing"
    ),
    "controller.tracking_error.joints": FieldDoc(
        "", "fed-back joints (sled legs: [BC])", allowed="at least one of the robot's joints"
    ),
    "controller.tracking_error.form": FieldDoc(
        "",
        "forward_model (Paper V) or amplitude (Papers I/II)",
        allowed=" | ".join(schema.ERROR_FORMS),
    ),
    "controller.tracking_error.forward_model_delay": FieldDoc(
        "steps", "forward-model delay d; null: the robot's identified (2)", (0, 60, False, False)
    ),
    "controller.tracking_error.forward_model_gain": FieldDoc(
        "", "expected / commanded amplitude", (0.0, 2.0, True, False)
    ),
    "controller.tracking_error.filter": FieldDoc(
        "", "low-pass coefficient on the error", (0.0, 1.0, False, True)
    ),
    "controller.adaptation": FieldDoc(
        "",
        "the frequency-adaptation mechanism, a tagged union (YAML tag = mechanism)",
        allowed=" | ".join(f"!{t.__name__}" for t in schema.ADAPTATIONS),
    ),
    "perturbations.supply[].time": FieldDoc(
        "s", "from this time on (steps in time order)", (0.0, None, False, False)
    ),
    "perturbations.supply[].voltage": FieldDoc("V", "the supply", allowed=_SERVO_RANGE),
    "perturbations.current[].time": FieldDoc(
        "s", "from this time on (steps in time order)", (0.0, None, False, False)
    ),
    "perturbations.current[].reduction": FieldDoc(
        "A",
        "servo current limit lowered this much below nominal (0 restores it)",
        (0.0, None, False, True),
        "below the servos' stall current at the supply",
    ),
    "perturbations.blocks[].body": FieldDoc(
        "",
        "the body held",
        allowed="MORF foot0…foot5, body; sled legs foot, body; any link of the robot",
    ),
    "perturbations.blocks[].start": FieldDoc("s", "hold from", (0.0, None, False, False)),
    "perturbations.blocks[].end": FieldDoc("s", "hold until", allowed="after start"),
    "perturbations.blocks[].stiffness": FieldDoc(
        "N/m", "spring of the hold", (0.0, 1e6, True, False)
    ),
    "perturbations.modules[].module": FieldDoc(
        "", "a motor-layer module (pattern cpg_rbf)", allowed="a module name"
    ),
    "perturbations.modules[].start": FieldDoc("s", "window from", (0.0, None, False, False)),
    "perturbations.modules[].end": FieldDoc("s", "window until", allowed="after start"),
    "perturbations.modules[].enabled": FieldDoc("", "the module's state inside the window"),
    "perturbations.sensor_noise_variance": FieldDoc(
        "rad²", "Gaussian noise on the joint angles the controller sees", (0.0, 0.1, False, False)
    ),
    "logging.period": FieldDoc(
        "s", "sample period of the logs", (None, 1.0, False, False), "from the plant step"
    ),
    "logging.joints": FieldDoc("", "log joint targets, positions and velocities"),
    "logging.torques": FieldDoc("", "log joint torques"),
    "logging.body": FieldDoc("", "log the body's pose and velocity and MORF's feet"),
    "controller.adaptation!DualLearner.parameter_set": FieldDoc(
        "", "a published learner set", allowed=" | ".join(schema.LEARNER_PARAMETER_SETS)
    ),
    "controller.adaptation!DualLearner.bias": FieldDoc(
        "rad", "β; null: the parameter set's own", (-1.0, 1.0, False, False)
    ),
    "controller.adaptation!DualLearner.phi_min": _PHI_MIN,
    "controller.adaptation!DualLearner.phi_max": _PHI_MAX,
    "controller.adaptation!DualLearner.start_delay_steps": FieldDoc(
        "steps", "controller steps before the learner starts", (0, 10_000_000, False, False)
    ),
    "controller.adaptation!Afdc.phase_shift": FieldDoc(
        "rad", "desired phase shift Δφ of the fed-back joint", (-_PI, _PI, False, False)
    ),
    "controller.adaptation!Afdc.phi_min": _PHI_MIN,
    "controller.adaptation!Afdc.phi_max": _PHI_MAX,
    "controller.adaptation!HopfAfo.phi_min": _PHI_MIN,
    "controller.adaptation!HopfAfo.phi_max": _PHI_MAX,
}
# The dual integral learner has the dual learner's settings.
for _name in ("parameter_set", "bias", "phi_min", "phi_max", "start_delay_steps"):
    FIELD_DOCS[f"controller.adaptation!DualIntegralLearner.{_name}"] = FIELD_DOCS[
        f"controller.adaptation!DualLearner.{_name}"
    ]


# --------------------------------------------------------------------------- schema walk


@dataclass(frozen=True)
class SchemaField:
    """One field of the scenario schema: dotted key, type text and default value."""

    key: str
    type: str
    default: object


def _type_text(tp) -> str:
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin is list:
        return f"list of {_type_text(args[0])}"
    if args and type(None) in args:
        rest = [a for a in args if a is not type(None)]
        return f"{' | '.join(_type_text(a) for a in rest)} or null"
    return getattr(tp, "__name__", str(tp))


def _default(f: dataclasses.Field):
    if f.default is not dataclasses.MISSING:
        return f.default
    return f.default_factory()


def schema_fields(cls=None, prefix: str = "") -> list[SchemaField]:
    """Every leaf field of the scenario schema, in declaration order.

    Nested dataclasses are walked; list items get ``[]`` in their key; the
    adaptation union is listed as itself plus ``controller.adaptation!Tag.field``
    for each variant's fields. Runtime fields (``base_dir``, ``source``) are left out.
    """
    cls = cls or schema.Scenario
    hints = typing.get_type_hints(cls)
    out: list[SchemaField] = []
    for f in dataclasses.fields(cls):
        if f.name in schema._RUNTIME_FIELDS:
            continue
        key, tp = f"{prefix}{f.name}", hints[f.name]
        args = typing.get_args(tp)
        if key == UNION_KEY:
            out.append(SchemaField(key, "tagged union", _default(f)))
            for variant in schema.ADAPTATIONS:
                out += schema_fields(variant, f"{key}!{variant.__name__}.")
        elif dataclasses.is_dataclass(tp):
            out += schema_fields(tp, f"{key}.")
        elif typing.get_origin(tp) is list and args and dataclasses.is_dataclass(args[0]):
            out += schema_fields(args[0], f"{key}[].")
        else:
            out.append(SchemaField(key, _type_text(tp), _default(f)))
    return out


def _default_text(value) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, float):
        return repr(value)
    if dataclasses.is_dataclass(value):
        return f"{schema.mechanism_tag(value)} {{}}"
    return str(value)


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def scenario_reference() -> str:
    """The scenario reference page (Markdown)."""
    rows = {f.key: f for f in schema_fields()}
    lines = [
        "# Scenario reference",
        "",
        "<!-- Generated by `python -m morf_drake.docs_gen docs` from the schema in",
        "     morf_drake/scenario.py; tests/docs checks it. Do not edit by hand. -->",
        "",
        "Every field of a scenario file, by its dotted key (the key `--set` takes).",
        "Defaults are those of the schema's dataclasses; `null` means the default",
        "of the system that owns the value (stated in the resolved `scenario.yaml` a",
        "run writes). Ranges are checked before anything is built: a value outside",
        "stops the run with one line naming the dotted key and the range.",
        "List items are keyed `list[].field` here; on the command line one item is",
        "`list[0].field`.",
        "",
    ]
    sections = [
        ("Run", ("description", "duration", "seed")),
        ("robot", ("robot.",)),
        ("controller", ("controller.",)),
        ("perturbations", ("perturbations.",)),
        ("logging", ("logging.",)),
    ]
    for title, prefixes in sections:
        lines += [f"## {title}", "", *_TABLE_HEAD]
        for key, f in rows.items():
            if "!" in key or not key.startswith(prefixes):
                continue
            if prefixes[0].endswith(".") or key in prefixes:
                lines.append(_row(key, f))
        lines.append("")
    lines += [
        "## controller.adaptation mechanisms",
        "",
        "`controller.adaptation` takes one of these tags, each with only its own",
        "settings, e.g. `adaptation: !DualIntegralLearner {parameter_set: paper5}`.",
        "",
    ]
    for variant in schema.ADAPTATIONS:
        tag = variant.__name__
        doc = (variant.__doc__ or "").strip().splitlines()[0]
        lines += [f"### !{tag}", "", doc, ""]
        keys = [k for k in rows if k.startswith(f"{UNION_KEY}!{tag}.")]
        if not keys:
            lines += ["No settings.", ""]
            continue
        lines += [
            "| key | type | default | unit | allowed | meaning |",
            "|---|---|---|---|---|---|",
        ]
        lines += [_row(k, rows[k], display=f"{UNION_KEY}.{k.split('.')[-1]}") for k in keys]
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


_TABLE_HEAD = ("| key | type | default | unit | allowed | meaning |", "|---|---|---|---|---|---|")


def _row(key: str, f: SchemaField, display: str | None = None) -> str:
    d = FIELD_DOCS[key]
    cells = [
        f"`{display or key}`",
        f.type,
        f"`{_default_text(f.default)}`",
        d.unit,
        d.range_text(),
        d.doc,
    ]
    return "| " + " | ".join(_cell(c) for c in cells) + " |"


# --------------------------------------------------------------------------- CLI


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _usage(parser: argparse.ArgumentParser) -> str:
    formatter = argparse.HelpFormatter(parser.prog, width=88)
    formatter.add_usage(parser.usage, parser._actions, parser._mutually_exclusive_groups)
    return formatter.format_help().strip()


def _option_rows(parser: argparse.ArgumentParser) -> list[str]:
    rows = ["| argument | value | default | meaning |", "|---|---|---|---|"]
    for a in parser._actions:
        if isinstance(a, argparse._HelpAction | argparse._SubParsersAction):
            continue
        name = ", ".join(a.option_strings) or a.dest
        if a.option_strings and a.nargs != 0:
            value = a.metavar or a.dest.upper()
        elif not a.option_strings:
            value = "one or more" if a.nargs in ("*", "+") else "required"
        else:
            value = ""
        if a.required and a.option_strings:
            value = f"{value} (required)"
        default = a.default
        shown = "" if default in (None, False, [], argparse.SUPPRESS) else f"`{default}`"
        rows.append(
            "| " + " | ".join(_cell(c) for c in (f"`{name}`", value, shown, a.help or "")) + " |"
        )
    return rows


def cli_reference() -> str:
    """The command-line reference page (Markdown), from ``morf_drake.cli.make_parser``."""
    from morf_drake.cli import make_parser

    parser = make_parser()
    lines = [
        "# Command-line reference",
        "",
        "<!-- Generated by `python -m morf_drake.docs_gen docs` from the argparse parser",
        "     in morf_drake/cli.py; tests/docs checks it. Do not edit by hand. -->",
        "",
        parser.description or "",
        "",
        "```text",
        _usage(parser),
        "```",
        "",
        *_option_rows(parser),
        "",
    ]
    for name, sub in _subparsers(parser).items():
        lines += [f"## morf-drake {name}", "", sub.description or "", "", "```text"]
        lines += [_usage(sub), "```", "", *_option_rows(sub), ""]
    return "\n".join(lines).rstrip() + "\n"


#: Generated pages: file name in docs/ → function returning its text.
PAGES = {"scenario_reference.md": scenario_reference, "cli_reference.md": cli_reference}


def main(argv: list[str] | None = None) -> int:
    """Write the generated pages into the folder given (default ``docs``)."""
    argv = sys.argv[1:] if argv is None else argv
    folder = Path(argv[0] if argv else "docs")
    folder.mkdir(parents=True, exist_ok=True)
    for name, page in PAGES.items():
        (folder / name).write_text(page(), encoding="utf-8")
        print(f"wrote {folder / name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
