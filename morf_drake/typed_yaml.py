"""Typed YAML files: raw data checked key by key against a dataclass schema, then typed.

The package's files (scenarios, learning tasks, studies) are YAML read into
dataclasses with ``pydrake.common.yaml.yaml_load_typed``. This module is the
layer under all of them:

* :func:`parse_yaml` reads one document with YAML 1.2 floats (``1e-3``),
  ``!Tag`` mappings as ``_tag`` items, and duplicate keys rejected with both
  lines named;
* :func:`check_keys` walks the raw data against the schema (dataclasses,
  Drake config structs, ``list[...]``, ``Optional[...]`` and unions of
  dataclasses chosen by their ``!Tag``) and reports an unknown key or a wrong
  type with its dotted path and the file's name, before Drake sees the data;
* :func:`load_typed` and :func:`dump_raw` / :func:`raw_of` go between raw data
  and the typed objects;
* :func:`split_dotted_key`, :func:`set_dotted` and :func:`apply_dotted_override`
  apply ``dotted.key=value`` overrides (``--set``), list items as ``[i]``, to a
  typed object or to plain data.

Every problem raises ``error``: a :class:`TypedYamlError` by default, or the
exception class a file kind passes (its own subclass, or any class taking the
message), whose ``field`` is the dotted key at fault when there is one.
"""

import copy
import dataclasses
import re
import typing
from collections.abc import Callable, Iterable

import yaml
from pydrake.common import yaml as _drake_yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

#: Fields that record where a file was read from: never written in a file, not keys of it.
RUNTIME_FIELDS = ("base_dir", "source")


class TypedYamlError(ValueError):
    """A typed YAML file or value a user can fix; the message says what and where.

    ``field`` is the dotted key at fault, when there is one.
    """

    def __init__(self, message: str, field: str | None = None):
        super().__init__(message)
        self.field = field


#: The exception class a file kind raises: a :class:`TypedYamlError` subclass (given
#: ``field``), or any exception class taking the message alone (``field`` set after).
ErrorType = Callable[..., Exception]


def _error(error: ErrorType, message: str, field: str | None = None) -> Exception:
    """``error`` made with ``message``, its ``field`` the dotted key at fault."""
    if isinstance(error, type) and issubclass(error, TypedYamlError):
        return error(message, field=field)
    e = error(message)
    try:
        e.field = field
    except AttributeError:
        pass
    return e


#: A check run on every node before the walker's own (``hook(raw, schema, path, source)``),
#: which may raise a better message for a known old form of the data.
NodeHook = Callable[[typing.Any, typing.Any, str, str], None]


# --------------------------------------------------------------------------- reading and writing


#: YAML 1.2 floats that YAML 1.1 (PyYAML) reads as strings, e.g. ``1e-3``.
_FLOAT_12 = re.compile(r"^[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?$")


class TaggedLoader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2 floats (``1e-3``) and ``!Tag`` mappings as ``_tag`` items."""


#: :class:`TaggedLoader` on libyaml's parser where PyYAML has it: the same
#: documents, several times faster. Its syntax errors point elsewhere at times
#: (the end of the text), so a text it refuses is read again by
#: :class:`TaggedLoader` for the message.
FastTaggedLoader = (
    type("FastTaggedLoader", (yaml.CSafeLoader,), {"__doc__": TaggedLoader.__doc__})
    if getattr(yaml, "__with_libyaml__", False)
    else TaggedLoader
)

# Tried after YAML 1.1's own int and float resolvers, so integers stay integers.
for _loader in {TaggedLoader, FastTaggedLoader}:
    _loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+.0123456789"))


def _construct_tagged(loader, tag_suffix, node):
    if isinstance(node, yaml.ScalarNode) and node.value == "":
        data = {}
    elif isinstance(node, yaml.MappingNode):
        data = loader.construct_mapping(node, deep=True)
    else:
        raise yaml.constructor.ConstructorError(
            None,
            None,
            f"the tag !{tag_suffix} needs a mapping, e.g. !{tag_suffix} {{}}",
            node.start_mark,
        )
    data["_tag"] = f"!{tag_suffix}"
    return data


for _loader in {TaggedLoader, FastTaggedLoader}:
    _loader.add_multi_constructor("!", _construct_tagged)


def _represent_tagged_dict(dumper, data):
    """A mapping; one with a ``_tag`` item as a ``!Tag`` mapping of the other items."""
    if "_tag" in data:
        data = dict(data)
        tag = data.pop("_tag")
        return dumper.represent_mapping(tag, data)
    return yaml.representer.SafeRepresenter.represent_dict(dumper, data)


class TaggedDumper(yaml.SafeDumper):
    """SafeDumper writing ``_tag`` items back as ``!Tag`` mappings."""


TaggedDumper.add_representer(dict, _represent_tagged_dict)


#: :class:`TaggedDumper` on libyaml's emitter where PyYAML has it. It writes the
#: same data (the representers are the same Python code) but not always the
#: same text (line breaks, quoting), so it is used only for the text
#: :func:`load_typed` hands to Drake's loader, never for files.
FastTaggedDumper = (
    type("FastTaggedDumper", (yaml.CSafeDumper,), {"__doc__": TaggedDumper.__doc__})
    if getattr(yaml, "__with_libyaml__", False)
    else TaggedDumper
)
FastTaggedDumper.add_representer(dict, _represent_tagged_dict)


#: ``yaml.SafeLoader`` on libyaml's parser where PyYAML has it: the same data
#: as ``yaml.safe_load`` (the constructor and resolver are the same Python code),
#: several times faster.
FastSafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def safe_load(text):
    """``yaml.safe_load(text)`` on :data:`FastSafeLoader` (raises ``yaml.YAMLError``)."""
    return yaml.load(text, Loader=FastSafeLoader)


def dump_raw(raw, *, allow_unicode: bool = True) -> str:
    """Raw data as YAML text: keys in order, ``_tag`` items as ``!Tag``, lines up to 100."""
    return yaml.dump(
        raw, Dumper=TaggedDumper, sort_keys=False, allow_unicode=allow_unicode, width=100
    )


def raw_of(obj, schema=None):
    """The raw data of a typed object (``yaml_dump_typed`` read back, tags as ``_tag``)."""
    text = yaml_dump_typed(obj, schema=schema if schema is not None else type(obj))
    return yaml.load(text, Loader=FastTaggedLoader)


def format_yaml_error(e: yaml.YAMLError) -> str:
    """A YAML error as ``line L, column C: problem`` (or the problem alone)."""
    mark = getattr(e, "problem_mark", None)
    problem = getattr(e, "problem", None) or str(e).splitlines()[0]
    if mark is not None:
        return f"line {mark.line + 1}, column {mark.column + 1}: {problem}"
    return problem


def _check_duplicates(node, path: str, source: str, error: ErrorType) -> None:
    if isinstance(node, yaml.MappingNode):
        seen: dict = {}
        for key_node, value_node in node.value:
            key = key_node.value
            dotted = f"{path}.{key}" if path else str(key)
            if key in seen:
                raise _error(
                    error,
                    f"{source}: duplicate key '{dotted}' (lines {seen[key] + 1} and "
                    f"{key_node.start_mark.line + 1}); keep one",
                    field=dotted,
                )
            seen[key] = key_node.start_mark.line
            _check_duplicates(value_node, dotted, source, error)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _check_duplicates(item, f"{path}[{i}]", source, error)


def parse_yaml(
    text: str, source: str, what: str = "not valid YAML", *, error: ErrorType = TypedYamlError
):
    """Raw data of one YAML document (None if empty); duplicate keys rejected.

    A syntax error reads ``{source}: {what}: line L, column C: problem``.
    """
    for cls in dict.fromkeys((FastTaggedLoader, TaggedLoader)):
        loader = cls(text)
        try:
            node = loader.get_single_node()
            if node is None:
                return None
            _check_duplicates(node, "", source, error)
            return loader.construct_document(node)
        except yaml.YAMLError as e:
            if cls is TaggedLoader:
                raise _error(error, f"{source}: {what}: {format_yaml_error(e)}") from None
        finally:
            loader.dispose()
    raise AssertionError("unreachable: TaggedLoader reads or raises")


#: Drake's merge of parsed YAML data into a typed object and its options, when the
#: installed Drake has them under these names (Drake 1.x); None: use the text.
_DIRECT_MERGE = (
    (_drake_yaml._merge_yaml_dict_into_target, _drake_yaml._LoadYamlOptions)
    if hasattr(_drake_yaml, "_merge_yaml_dict_into_target")
    and hasattr(_drake_yaml, "_LoadYamlOptions")
    else None
)


def load_typed(raw, schema, source: str, defaults=None, *, error: ErrorType = TypedYamlError):
    """Load checked raw data (tags explicit) with ``yaml_load_typed`` on top of ``defaults``.

    ``defaults``: the object the data edits (default: ``schema()``); Drake's
    own complaints are reported as ``{source}: {message}``.

    ``yaml_load_typed`` takes YAML text, which it parses with PyYAML's
    pure-Python loader before merging the data into the object. Where the
    installed Drake has the merge step it uses for that
    (``_merge_yaml_dict_into_target``), the raw data is handed to it directly,
    as the document Drake's parse of its YAML dump would give (a fresh copy,
    root keys starting with ``_`` dropped): the same object, without writing
    and re-reading the text (``tests/test_typed_yaml.py`` compares the two on
    every bundled file). Otherwise the text round trip is used.
    """
    defaults = defaults if defaults is not None else schema()
    try:
        if _DIRECT_MERGE is None:
            return yaml_load_typed(
                schema=schema,
                data=yaml.dump(raw, Dumper=FastTaggedDumper, sort_keys=False, allow_unicode=True),
                defaults=defaults,
            )
        return _load_typed_direct(raw, schema, defaults)
    except (RuntimeError, ValueError, TypeError, AssertionError) as e:
        raise _error(error, f"{source}: {e}") from None


def _load_typed_direct(raw, schema, defaults):
    """``yaml_load_typed(schema=, data=<raw dumped>, defaults=)`` without the text (see above)."""
    merge, options_type = _DIRECT_MERGE
    if not isinstance(raw, dict):
        raise RuntimeError(f"YAML root was a {type(raw)} but should have been a dict")
    document = {
        k: v for k, v in _plain_copy(raw).items() if not (isinstance(k, str) and k.startswith("_"))
    }
    result = copy.deepcopy(defaults)
    merge(
        options=options_type(
            allow_yaml_with_no_schema=False,
            allow_schema_with_no_yaml=True,
            retain_map_defaults=True,
        ),
        yaml_dict=document,
        target=result,
        target_schema=schema,
    )
    return result


def _plain_copy(value):
    """A copy of plain YAML data (dicts, lists, scalars), as Drake's parse would give it
    (which adds a tagged mapping's ``_tag`` item after the others)."""
    if isinstance(value, dict):
        out = {k: _plain_copy(v) for k, v in value.items() if k != "_tag"}
        if "_tag" in value:
            out["_tag"] = value["_tag"]
        return out
    if isinstance(value, list):
        return [_plain_copy(v) for v in value]
    return value


# --------------------------------------------------------------------------- key walker


def check_keys(
    raw,
    schema,
    path: str,
    source: str,
    current=None,
    *,
    error: ErrorType = TypedYamlError,
    hook: NodeHook | None = None,
    hidden: tuple[str, ...] = RUNTIME_FIELDS,
    _tagged: bool = False,
):
    """Walk raw YAML data against the schema; report unknown keys and wrong types.

    Understands dataclasses, Drake config structs, ``list[...]``,
    ``Optional[...]`` and unions of dataclasses (chosen by a ``!Tag``, the
    class name; untagged: the type of ``current`` if given, else the first
    type). ``hidden`` fields are not keys of the file; ``hook`` is called on
    every node first. Returns ``raw``, with the tag made explicit on union
    mappings.
    """
    if hook is not None:
        hook(raw, schema, path, source)
    options = dict(error=error, hook=hook, hidden=hidden)
    origin = typing.get_origin(schema)
    args = typing.get_args(schema)
    if origin in (typing.Union, type(int | None)):
        members = [a for a in args if a is not type(None)]
        if raw is None:
            if len(members) < len(args):
                return raw
            raise _error(error, f"{source}: '{path}' must not be null", field=path)
        if len(members) == 1:
            return check_keys(raw, members[0], path, source, current, **options)
        return check_union(raw, members, path, source, current, **options)
    if dataclasses.is_dataclass(schema):
        if not isinstance(raw, dict):
            where = f"'{path}'" if path else "the document root"
            raise _error(error, f"{source}: {where} must be a mapping, got {raw!r}", field=path)
        if "_tag" in raw and not _tagged:
            raise _error(
                error,
                f"{source}: '{path or 'the document root'}' takes no tag, got {raw['_tag']}",
                field=path,
            )
        hints = typing.get_type_hints(schema)
        names = [f.name for f in dataclasses.fields(schema) if f.name not in hidden]
        for key, value in raw.items():
            dotted = f"{path}.{key}" if path else str(key)
            if key == "_tag":
                continue
            if key not in names:
                allowed = ", ".join(names) if names else "none"
                owner = f" of !{schema.__name__}" if _tagged else ""
                raise _error(
                    error,
                    f"{source}: unknown key '{dotted}'{owner}; allowed keys here: {allowed}",
                    field=dotted,
                )
            sub = getattr(current, key, None) if current is not None else None
            raw[key] = check_keys(value, hints[key], dotted, source, sub, **options)
        return raw
    if hasattr(schema, "__fields__") and not dataclasses.is_dataclass(schema):
        # A Drake config struct (e.g. MultibodyPlantConfig): its keys.
        if not isinstance(raw, dict):
            raise _error(error, f"{source}: '{path}' must be a mapping, got {raw!r}", field=path)
        names = [f.name for f in schema.__fields__]
        for key in raw:
            if key not in names:
                dotted = f"{path}.{key}"
                raise _error(
                    error,
                    f"{source}: unknown key '{dotted}'; allowed keys here: {', '.join(names)}",
                    field=dotted,
                )
        return raw
    if origin is list:
        if not isinstance(raw, list):
            raise _error(error, f"{source}: '{path}' must be a list, got {raw!r}", field=path)
        (item,) = args
        return [check_keys(v, item, f"{path}[{i}]", source, **options) for i, v in enumerate(raw)]
    if schema in (float, int):
        if isinstance(raw, bool) or not isinstance(raw, int | float):
            raise _error(error, f"{source}: '{path}' must be a number, got {raw!r}", field=path)
        if schema is int and not float(raw).is_integer():
            raise _error(error, f"{source}: '{path}' must be an integer, got {raw!r}", field=path)
    elif schema is bool and not isinstance(raw, bool):
        raise _error(error, f"{source}: '{path}' must be true or false, got {raw!r}", field=path)
    elif schema is str and not isinstance(raw, str):
        raise _error(error, f"{source}: '{path}' must be a string, got {raw!r}", field=path)
    return raw


def check_union(
    raw,
    options: list,
    path: str,
    source: str,
    current=None,
    *,
    error: ErrorType = TypedYamlError,
    hook: NodeHook | None = None,
    hidden: tuple[str, ...] = RUNTIME_FIELDS,
):
    """Check a tagged mapping against the dataclasses of a union (see :func:`check_keys`)."""
    if not isinstance(raw, dict):
        raise _error(
            error,
            f"{source}: '{path}' must be a tagged mapping, one of "
            f"{', '.join('!' + o.__name__ + ' {...}' for o in options)}; got {raw!r}",
            field=path,
        )
    tag = raw.get("_tag")
    if tag is None:
        chosen = type(current) if type(current) in options else options[0]
        raw = {"_tag": f"!{chosen.__name__}", **raw}
    else:
        by_name = {f"!{o.__name__}": o for o in options}
        if tag not in by_name:
            raise _error(
                error,
                f"{source}: '{path}' has the unknown tag {tag}; allowed: {', '.join(by_name)}",
                field=path,
            )
        chosen = by_name[tag]
    sub = current if isinstance(current, chosen) else None
    return check_keys(
        raw, chosen, path, source, sub, error=error, hook=hook, hidden=hidden, _tagged=True
    )


# --------------------------------------------------------------------------- dotted overrides


_KEY_PART = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[[0-9]+\])*)$")


def split_dotted_key(
    key: str,
    source: str = "",
    *,
    example: str = "robot.name",
    error: ErrorType = TypedYamlError,
) -> list:
    """``a.b[1].c`` → ``["a", "b", 1, "c"]``; a malformed key raises ``error``.

    The message reads ``{source}: '{key}' is not a dotted key (e.g. {example})``.
    """
    path: list = []
    for part in key.split("."):
        m = _KEY_PART.match(part)
        if not m:
            where = f"{source}: " if source else ""
            raise _error(error, f"{where}'{key}' is not a dotted key (e.g. {example})")
        path.append(m.group(1))
        path += [int(i) for i in re.findall(r"\[([0-9]+)\]", m.group(2))]
    return path


def set_dotted(
    raw,
    path: list,
    value,
    source: str,
    *,
    key: str = "",
    create: bool = False,
    error: ErrorType = TypedYamlError,
) -> bool:
    """Set the item a split dotted key names in plain nested data; True if it was set.

    A list index must name an existing item (the error says how many the list
    has). A mapping key that is missing on the way is created with
    ``create`` (an empty mapping, or an empty list before an index);
    otherwise nothing is set and False is returned, so that a schema walker
    can name the unknown key. ``key``: the key as written, for messages.
    """
    key = key or ".".join(str(p) for p in path)
    node, where = raw, ""
    for i, p in enumerate(path[:-1]):
        if isinstance(p, int):
            if not isinstance(node, list):
                raise _error(error, f"{source}: '{where}' is not a list")
            if p >= len(node):
                raise _error(
                    error,
                    f"{source}: '{where}[{p}]' does not exist; the list has {len(node)} item(s)",
                )
        else:
            if not isinstance(node, dict):
                if create:
                    raise _error(error, f"{source}: '{key}' does not name a field")
                return False
            if p not in node or (create and node[p] is None):
                if not create:
                    return False
                node[p] = [] if isinstance(path[i + 1], int) else {}
        where += f"[{p}]" if isinstance(p, int) else (f".{p}" if where else p)
        node = node[p]
    last = path[-1]
    if isinstance(last, int):
        if not isinstance(node, list):
            raise _error(error, f"{source}: '{where}' is not a list")
        if last >= len(node):
            raise _error(
                error, f"{source}: '{key}' does not exist; the list has {len(node)} item(s)"
            )
    elif not isinstance(node, dict):
        if create:
            raise _error(error, f"{source}: '{key}' does not name a field")
        return False
    node[last] = value
    return True


def _tagged_paths(raw, path: tuple = ()) -> list[tuple[tuple, str]]:
    """Attribute paths of the mappings that carry a tag the user wrote, with the tag."""
    out = []
    if isinstance(raw, dict):
        if "_tag" in raw:
            out.append((path, raw["_tag"]))
        for k, v in raw.items():
            if k != "_tag":
                out += _tagged_paths(v, (*path, k))
    return out


def _reset_tagged(obj, prefix: tuple, tagged: list[tuple[tuple, str]]):
    """A copy of ``obj`` where each tagged union field is a fresh instance of its tag's class."""
    base = copy.deepcopy(obj)
    for sub, tag in tagged:
        names = (*prefix, *sub)
        owner = base
        for name in names[:-1]:
            owner = getattr(owner, name, None)
        if owner is None or not dataclasses.is_dataclass(owner):
            continue
        hint = typing.get_type_hints(type(owner)).get(names[-1])
        by_name = {f"!{t.__name__}": t for t in typing.get_args(hint)}
        if tag in by_name and hasattr(owner, names[-1]):
            setattr(owner, names[-1], by_name[tag]())
    return base


def apply_dotted_override(
    obj,
    item: str,
    label: str,
    *,
    schema=None,
    error: ErrorType = TypedYamlError,
    hook: NodeHook | None = None,
    hidden: tuple[str, ...] = RUNTIME_FIELDS,
    example: str = "robot.name",
):
    """One ``dotted.key=value`` override applied to ``obj``: (key as written, new object).

    ``value`` is YAML; a list replaces the whole list; ``[i]`` in the key
    names an existing list item. ``label`` starts every message.

    On a typed object (a dataclass of ``schema``, default its own type) the
    override is checked with :func:`check_keys` and loaded with
    ``yaml_load_typed`` on top of ``obj`` (``obj`` is not changed): a mapping
    edits the fields it gives; a key through a list item rewrites that item
    in a copy of the current list. A tagged value under a union
    (``controller.adaptation=!DualLearner {bias: 0.01}``) replaces the whole
    sub-object: the fields given, the tag's defaults for the rest, also when
    the tag is the current one's; an untagged mapping or a dotted key edits
    the current one.

    On plain data (a ``dict``, e.g. a file's raw data before its schema is
    applied) the value is set in place, creating missing mappings on the way.
    """
    if "=" not in item:
        raise _error(error, f"{label}: expected dotted.key=value, got {item!r}")
    key, value = item.split("=", 1)
    key = key.strip()
    path = split_dotted_key(key, label, example=example, error=error)
    parsed = parse_yaml(value, label, what="the value is not valid YAML", error=error)
    if not dataclasses.is_dataclass(obj):
        set_dotted(obj, path, parsed, label, key=key, create=True, error=error)
        return key, obj
    schema = schema if schema is not None else type(obj)
    tagged = _tagged_paths(parsed)
    first_index = next((i for i, p in enumerate(path) if isinstance(p, int)), None)
    if first_index is not None:
        # The override is the subtree down to the list, with the item rewritten.
        current = raw_of(obj, schema)
        set_dotted(current, path, parsed, label, key=key, error=error)
        parsed = current
        for p in path[:first_index]:
            parsed = parsed[p] if isinstance(parsed, dict) and p in parsed else None
        path = path[:first_index]
    doc: dict = {}
    node = doc
    for part in path[:-1]:
        node[part] = {}
        node = node[part]
    node[path[-1]] = parsed
    doc = check_keys(doc, schema, "", label, obj, error=error, hook=hook, hidden=hidden)
    base = obj
    if tagged and first_index is None:
        base = _reset_tagged(obj, tuple(path), tagged)
    return key, load_typed(doc, schema, label, defaults=base, error=error)


def apply_dotted_overrides(
    obj,
    overrides: Iterable[str],
    source: str,
    *,
    schema=None,
    error: ErrorType = TypedYamlError,
    hook: NodeHook | None = None,
    hidden: tuple[str, ...] = RUNTIME_FIELDS,
    example: str = "robot.name",
):
    """``dotted.key=value`` overrides applied in order (see :func:`apply_dotted_override`).

    Each item's messages start with ``{source} {item}`` (e.g. ``--set robot.name=x``).
    Returns the new object (plain data: ``obj`` itself, changed in place).
    """
    for item in overrides:
        _key, obj = apply_dotted_override(
            obj,
            item,
            f"{source} {item}",
            schema=schema,
            error=error,
            hook=hook,
            hidden=hidden,
            example=example,
        )
    return obj
