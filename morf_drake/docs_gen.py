"""Reference pages generated from the code: the scenario schema and the command line.

``python -m morf_drake.docs_gen [DOCS_DIR]`` writes ``scenario_reference.md``
(every field of :class:`morf_drake.scenario.Scenario` with its type and
default read from the dataclasses, and its unit, allowed range and meaning
from :data:`FIELD_DOCS`, read from ``scenario_fields.yaml``) and
``cli_reference.md`` (every subcommand and
option of :func:`morf_drake.cli.main.make_parser`). ``tests/docs`` checks that the
committed pages equal what this module generates, that :data:`FIELD_DOCS`
covers exactly the schema's fields, and that each numeric range stated here
is the one ``validate_scenario`` enforces.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import math
import re
import sys
import typing
from dataclasses import dataclass
from pathlib import Path

import yaml

from morf_drake import scenario as schema
from morf_drake.cli.main import make_parser
from morf_drake.robots.registry import SERVO_CHOICES
from morf_drake.systems.learners import LEARNER_PARAMETER_SETS
from morf_drake.systems.motor import ENCODINGS
from morf_drake.timing import CONTROL_PERIOD

#: Tagged-union variants are keyed ``controller.adaptation!Tag.field``.
UNION_KEY = "controller.adaptation"


@dataclass(frozen=True)
class FieldDoc:
    """What the dataclasses do not say about a scenario field (``scenario_fields.yaml``).

    ``unit``: physical unit ("" for none). ``range``: the interval
    ``validate_scenario`` enforces for every robot, as text (``(0, 3600]``,
    ``[0, ∞)``; π and 1/60 allowed; a side in words is not probed).
    ``allowed``: what depends on the robot or on other fields, in words;
    ``choices``: the options. ``doc``: one line of meaning.
    """

    unit: str
    doc: str
    range: str = ""
    allowed: str = ""
    choices: tuple[str, ...] = ()

    @property
    def bounds(self) -> tuple | None:
        """(low, high, low_open, high_open) of ``range``; None for a side not a number."""
        if not self.range:
            return None
        lo, hi = (part.strip() for part in self.range[1:-1].split(","))
        return (_parse(lo), _parse(hi), self.range[0] == "(", self.range[-1] == ")")

    def range_text(self) -> str:
        parts = [self.range, " | ".join(self.choices), self.allowed]
        return "; ".join(p for p in parts if p)


_NAMED = {"π": math.pi, "-π": -math.pi, "1/60": CONTROL_PERIOD}


def _parse(text: str):
    if text in _NAMED:
        return _NAMED[text]
    for kind in (int, float):
        try:
            value = kind(text)
        except ValueError:
            continue
        return None if math.isinf(value) else value
    return None  # ∞ or a bound in words


#: The option lists ``choices`` may name, from the schema.
_CHOICES = {
    "ROBOTS": schema.ROBOTS,
    "TERRAINS": schema.TERRAINS,
    "PATTERNS": schema.PATTERNS,
    "ENCODINGS": ENCODINGS,
    "ERROR_FORMS": schema.ERROR_FORMS,
    "AMPLITUDE_READING_CHOICES": schema.AMPLITUDE_READING_CHOICES,
    "SERVO_CHOICES": SERVO_CHOICES,
    "LEARNER_PARAMETER_SETS": tuple(LEARNER_PARAMETER_SETS),
    "ADAPTATIONS": tuple(f"!{t.__name__}" for t in schema.ADAPTATIONS),
}


def _field_docs() -> dict[str, FieldDoc]:
    raw = yaml.safe_load((Path(__file__).parent / "scenario_fields.yaml").read_text("utf-8"))
    docs = {}
    for key, entry in raw.items():
        entry = dict(entry)
        entry["choices"] = tuple(_CHOICES[entry["choices"]]) if "choices" in entry else ()
        docs[key] = FieldDoc(**entry)
    # The dual integral learner has the dual learner's settings.
    prefix = f"{UNION_KEY}!DualLearner."
    for key in [k for k in docs if k.startswith(prefix)]:
        docs[key.replace("!DualLearner.", "!DualIntegralLearner.")] = docs[key]
    return docs


#: Unit, range and meaning of every scenario field, by dotted key.
FIELD_DOCS: dict[str, FieldDoc] = _field_docs()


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
        if f.name in schema.RUNTIME_FIELDS:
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
        "     morf_drake/scenario/schema.py; tests/docs checks it. Do not edit by hand. -->",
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
            if a.choices and not a.metavar:
                value = "one of " + ", ".join(f"`{c}`" for c in a.choices)
        elif not a.option_strings:
            value = {"*": "zero or more", "+": "one or more", "?": "optional"}.get(
                a.nargs, "required"
            )
        else:
            value = ""
        if a.required and a.option_strings:
            value = f"{value} (required)"
        default = a.default
        shown = "" if default in (None, False, [], "", argparse.SUPPRESS) else f"`{default}`"
        rows.append(
            "| " + " | ".join(_cell(c) for c in (f"`{name}`", value, shown, a.help or "")) + " |"
        )
    return rows


def cli_reference() -> str:
    """The command-line reference page (Markdown), from ``morf_drake.cli.main.make_parser``."""
    parser = make_parser()
    lines = [
        "# Command-line reference",
        "",
        "<!-- Generated by `python -m morf_drake.docs_gen docs` from the argparse parser",
        "     in morf_drake/cli/main.py; tests/docs checks it. Do not edit by hand. -->",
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
        lines += _command_section(f"morf-drake {name}", sub, 2)
    return "\n".join(lines).rstrip() + "\n"


def _command_section(
    title: str, parser: argparse.ArgumentParser, level: int, help_text: str = ""
) -> list[str]:
    """A subcommand's section: description, usage, argument table; nested subcommands after.

    A subcommand with subcommands of its own (``policy export``, ``policy
    show``) lists them, each with its own section one heading level down.
    """
    nested = _subparsers(parser)
    lines = [f"{'#' * level} {title}", "", parser.description or help_text, "", "```text"]
    rows = _option_rows(parser)
    lines += [_usage(parser), "```", ""] + (rows + [""] if len(rows) > 2 else [])
    helps = _subcommand_helps(parser)
    if nested:
        lines += [f"* `{title} {n}`: {helps.get(n, '')}" for n in nested] + [""]
    for name, sub in nested.items():
        lines += _command_section(f"{title} {name}", sub, level + 1, helps.get(name, ""))
    return lines


def _subcommand_helps(parser: argparse.ArgumentParser) -> dict[str, str]:
    """Each subcommand's one-line help, by name."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return {a.dest: a.help or "" for a in action._choices_actions}
    return {}


def _all_commands(parser: argparse.ArgumentParser, prefix: str = "morf-drake"):
    """(``morf-drake CMD [SUB]``, parser) of every command with no subcommands, in order."""
    nested = _subparsers(parser)
    if not nested:
        yield prefix, parser
    for name, sub in nested.items():
        yield from _all_commands(sub, f"{prefix} {name}")


def synopsis() -> str:
    """The README's command-line synopsis: every command's usage (without ``-h``), in order.

    Each line is the usage line of :func:`cli_reference`'s section for the
    command, so the two agree; ``tests/docs`` checks the README holds it.
    """
    parser = make_parser()
    lines = []
    for _name, sub in _all_commands(parser):
        first, *rest = _usage(sub).removeprefix("usage: ").replace(" [-h]", "").splitlines()
        lines += [first, *(line.removeprefix(" " * len("usage: ")) for line in rest)]
    lines.append("morf-drake --version")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- cross-references

#: A Sphinx role in rendered docstring HTML: ``:func:`x``` becomes ``:func:<code>x</code>``.
ROLE_HTML = re.compile(
    r":(?:py:)?(?:func|class|meth|attr|data|mod|obj|exc|const):<code>(~?)([\w.]+)(\(\))?</code>"
)


@functools.lru_cache(maxsize=1)
def crossref_index() -> dict[str, str]:
    """Full identifier of every public object of ``morf_drake``, by full name and by suffix.

    A suffix (``RunMonitor``, ``Pibb.tell``, ``monitor.RunMonitor``) maps to
    its object only when no other object has it; docstrings cite names
    relative to their module, and the unique ones resolve.
    """
    # griffe (the API reference's reader) is a docs dependency: loaded only to build the site.
    import griffe

    package = griffe.load("morf_drake", resolve_aliases=False)
    full: set[str] = set()

    def walk(obj) -> None:
        for name, member in obj.members.items():
            if name.startswith("_") or member.is_alias:
                continue
            full.add(member.path)
            if member.is_module or member.is_class:
                walk(member)

    walk(package)
    index: dict[str, str] = {p: p for p in full}
    counts: dict[str, set[str]] = {}
    for path in full:
        parts = path.split(".")
        for k in range(1, len(parts)):
            counts.setdefault(".".join(parts[k:]), set()).add(path)
    for suffix, paths in counts.items():
        if suffix not in index and len(paths) == 1:
            index[suffix] = next(iter(paths))
    return index


def crossrefs(html: str, index: dict[str, str] | None = None) -> str:
    """Rendered docstring roles (``:func:`x```) as autorefs cross-references.

    A name found in :func:`crossref_index` becomes a link to its entry in
    the API reference (an optional autoref: an object without an entry is
    shown as code); ``~`` shows the last component only, as in Sphinx.
    Unknown names stay as code without the role.
    """
    index = crossref_index() if index is None else index

    def link(m: re.Match) -> str:
        tilde, name, parens = m.group(1), m.group(2), m.group(3) or ""
        title = f"<code>{name.rsplit('.', 1)[-1] if tilde else name}{parens}</code>"
        target = index.get(name.lstrip("."))
        if target is None:
            return title
        return f'<autoref identifier="{target}" optional>{title}</autoref>'

    return ROLE_HTML.sub(link, html)


def on_page_content(html: str, **_kwargs) -> str:
    """MkDocs hook (``hooks:`` in mkdocs.yml): docstring roles as cross-references."""
    return crossrefs(html)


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
