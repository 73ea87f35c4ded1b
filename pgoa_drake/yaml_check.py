"""Strict structural check of scenario YAML against its dataclass schema.

``pydrake.common.yaml.yaml_load_typed`` builds the dataclasses, but its errors do not say
where in the file the problem is. This walks the YAML node tree first, with the same
schema, and raises :class:`SchemaError` naming the dotted field path and the line.
"""

from __future__ import annotations

import dataclasses as dc
import difflib
import math
import re
import types
import typing

import yaml

_INT = "tag:yaml.org,2002:int"
_FLOAT = "tag:yaml.org,2002:float"
_BOOL = "tag:yaml.org,2002:bool"
_STR = "tag:yaml.org,2002:str"
_NULL = "tag:yaml.org,2002:null"
_MAP = "tag:yaml.org,2002:map"


class SchemaError(ValueError):
    """A YAML document does not fit its schema; ``field`` is the dotted path."""

    def __init__(self, field: str, message: str):
        super().__init__(f"{field}: {message}" if field else message)
        self.field = field
        self.message = message


_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)   # libyaml's, when PyYAML has it


def compose(text: str) -> yaml.Node | None:
    """Parse YAML text into a node tree; a syntax error becomes a SchemaError."""
    try:
        return yaml.compose(text, Loader=_LOADER)
    except RecursionError:
        raise SchemaError("", "invalid YAML: exceeded the maximum nesting depth") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise SchemaError("", f"invalid YAML: {problem}{where}") from None


MAX_DEPTH = 50
"""Nesting depth of lists and mappings (a scenario needs 6)."""


def expanded_size(node: yaml.Node, limit: int) -> int:
    """Nodes of the tree once every alias is expanded, counted without expanding them (each
    shared node once, times how often it is reached); SchemaError past `limit` or for an
    alias that contains itself."""
    sizes: dict[int, int] = {}
    on_path: set[int] = set()

    def size(n: yaml.Node) -> int:
        key = id(n)
        if key in sizes:
            return sizes[key]
        if key in on_path:
            raise SchemaError("", f"a recursive alias{_line(n)}")
        if len(on_path) >= MAX_DEPTH:
            raise SchemaError("", f"exceeded the maximum nesting depth of {MAX_DEPTH}{_line(n)}")
        total = 1
        if not isinstance(n, yaml.ScalarNode):
            on_path.add(key)
            children = n.value if isinstance(n, yaml.SequenceNode) else [c for kv in n.value for c in kv]
            for child in children:
                total += size(child)
                if total > limit:
                    break
            on_path.discard(key)
        sizes[key] = total
        if total > limit:
            raise SchemaError("", f"more than {limit:,} YAML nodes once aliases are expanded")
        return total

    return size(node)


def check(node: yaml.Node | None, schema: type, path: str = "") -> None:
    """Raise SchemaError unless `node` fits `schema` (a dataclass or a field type)."""
    if node is None:
        return
    _check(node, schema, path)


def _line(node: yaml.Node) -> str:
    return f" (line {node.start_mark.line + 1})"


def _describe(tp) -> str:
    if isinstance(tp, type):
        return tp.__name__
    return str(tp).replace("typing.", "")


def _is_union(tp) -> bool:
    return typing.get_origin(tp) in (typing.Union, types.UnionType)


def _check(node: yaml.Node, tp, path: str) -> None:
    if _is_union(tp):
        args = typing.get_args(tp)
        options = [a for a in args if a is not type(None)]
        if type(None) in args and isinstance(node, yaml.ScalarNode) and node.tag == _NULL:
            return
        if len(options) == 1:
            return _check(node, options[0], path)
        return _check_tagged(node, options, path)
    origin = typing.get_origin(tp)
    if origin is list:
        if not isinstance(node, yaml.SequenceNode):
            raise SchemaError(path, f"expected a list{_line(node)}")
        (item,) = typing.get_args(tp)
        for i, child in enumerate(node.value):
            _check(child, item, f"{path}[{i}]")
        return
    if dc.is_dataclass(tp):
        if node.tag and node.tag.startswith("!"):
            raise SchemaError(path, f"type tag {node.tag} not accepted here (only one type fits){_line(node)}")
        return _check_dataclass(node, tp, path)
    _check_scalar(node, tp, path)


def _check_tagged(node: yaml.Node, options: list, path: str) -> None:
    names = {o.__name__: o for o in options}
    if node.tag in (_MAP, None) or not node.tag.startswith("!"):
        chosen = options[0]  # yaml_load_typed's rule: untagged means the first option
    else:
        chosen = names.get(node.tag[1:])
        if chosen is None:
            known = ", ".join("!" + n for n in names)
            raise SchemaError(path, f"unknown type tag {node.tag} (expected one of {known}){_line(node)}")
    _check_dataclass(node, chosen, path)


def _check_dataclass(node: yaml.Node, tp, path: str) -> None:
    if not isinstance(node, yaml.MappingNode):
        raise SchemaError(path, f"expected a mapping of {tp.__name__} fields{_line(node)}")
    hints = typing.get_type_hints(tp)
    fields = {f.name for f in dc.fields(tp)}
    seen = set()
    for key_node, value_node in node.value:
        if not isinstance(key_node, yaml.ScalarNode):
            raise SchemaError(path, f"keys must be plain names{_line(key_node)}")
        key = key_node.value
        child = f"{path}.{key}" if path else str(key)
        if key not in fields:
            guess = difflib.get_close_matches(str(key), sorted(fields), n=1)
            hint = f"; did you mean '{guess[0]}'?" if guess else f" (known: {', '.join(sorted(fields))})"
            raise SchemaError(child, f"unknown key{hint}{_line(key_node)}")
        if key in seen:
            raise SchemaError(child, f"duplicate key{_line(key_node)}")
        seen.add(key)
        _check(value_node, hints[key], child)


_DECIMAL_INT = re.compile(r"^[-+]?(0|[1-9][0-9]*)$")
_PLAIN_FLOAT = re.compile(r"^[-+]?([0-9]+\.[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$")
_EXPONENT_FLOAT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+$")


def _as_number(tag: str, value: str) -> float | None:
    """The float a scalar stands for, or None. YAML 1.1 (PyYAML) reads '1e3' as a string;
    drake's loader takes it as a number, so we do too."""
    if tag == _INT and _DECIMAL_INT.match(value):
        return float(value)
    if tag == _FLOAT and _PLAIN_FLOAT.match(value):
        return float(value)
    if tag in (_INT, _FLOAT):
        return float(yaml.safe_load(value))
    if tag == _STR and _EXPONENT_FLOAT.match(value.strip()):
        return float(value)
    return None


def _check_scalar(node: yaml.Node, tp, path: str) -> None:
    if not isinstance(node, yaml.ScalarNode):
        raise SchemaError(path, f"expected {_describe(tp)}, got a {'list' if isinstance(node, yaml.SequenceNode) else 'mapping'}{_line(node)}")
    tag, value = node.tag, node.value
    if tp is float:
        number = _as_number(tag, value)
        if number is None:
            raise SchemaError(path, f"expected a number, got '{value}'{_line(node)}")
        if not math.isfinite(number):
            raise SchemaError(path, f"must be finite, got '{value}'{_line(node)}")
    elif tp is int:
        if tag != _INT:
            raise SchemaError(path, f"expected an integer, got '{value}'{_line(node)}")
    elif tp is bool:
        if tag != _BOOL:
            raise SchemaError(path, f"expected true or false, got '{value}'{_line(node)}")
    elif tp is str:
        if tag != _STR:
            raise SchemaError(path, f"expected a string, got '{value}'{_line(node)}")
    else:
        raise SchemaError(path, f"unsupported field type {_describe(tp)}")
