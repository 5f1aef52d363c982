"""Strict YAML for site files: safe tags only, YAML 1.2 booleans (`yes` stays the string
'yes'), no duplicate keys, finite numbers only, and aliases counted before anything is
expanded (a 1.6 kB "billion laughs" file fails at once instead of growing past 3 GB)."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import yaml

from pvt_app.boundary import reading
from pvt_app.errors import InputError, excerpt, shorten

MAX_NODES = 200_000  # expanded YAML nodes (scalars, lists, mappings) in one file
_BOOL = "tag:yaml.org,2002:bool"


class _Refused(yaml.YAMLError):
    def __init__(self, mark: Any, what: str) -> None:
        super().__init__(what)
        self.problem_mark, self.problem = mark, what


class StrictLoader(yaml.SafeLoader):
    """SafeLoader with the rules above (the resolver table is this class's own copy)."""

    yaml_implicit_resolvers = {
        first: [(tag, rx) for tag, rx in resolvers if tag != _BOOL]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }

    def compose_document(self) -> Any:
        node = super().compose_document()
        _check_size(node)
        return node

    def construct_mapping(self, node: Any, deep: bool = False) -> Any:
        seen: dict[Any, Any] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if isinstance(key, str | int | float | bool) and key in seen:
                raise _Refused(key_node.start_mark, f"duplicate key {excerpt(key, 40)} "
                               f"(first at line {seen[key].line + 1}); a later one would replace it")
            if isinstance(key, str | int | float | bool):
                seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep=deep)

    def construct_yaml_float(self, node: Any) -> float:
        value = super().construct_yaml_float(node)
        if not math.isfinite(value):
            raise _Refused(node.start_mark, f"expected a finite number, got {excerpt(node.value, 30)}")
        return value

    def construct_yaml_str(self, node: Any) -> str:
        # A number field given the text "inf" would become infinite in pydantic's lax mode.
        value = super().construct_yaml_str(node)
        if _non_finite(value):
            raise _Refused(node.start_mark, f"expected a finite number, got {excerpt(value, 30)}")
        return value


def _non_finite(text: str) -> bool:
    """'inf', 'nan', '1e999': text that a number field would read as a non-finite number."""
    if len(text) > 400:
        return False
    try:
        return not math.isfinite(float(text))
    except ValueError:
        return False
StrictLoader.add_constructor("tag:yaml.org,2002:str", StrictLoader.construct_yaml_str)
StrictLoader.add_implicit_resolver(_BOOL, re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))
StrictLoader.add_constructor("tag:yaml.org,2002:float", StrictLoader.construct_yaml_float)


def _check_size(root: Any) -> None:
    """Count the nodes the document expands to, memoised per node, so shared (aliased)
    subtrees are counted as often as they would be copied without copying them."""
    sizes: dict[int, int] = {}

    def size(node: Any) -> int:
        if id(node) in sizes:
            return sizes[id(node)]
        sizes[id(node)] = 1  # a recursive alias counts once instead of looping
        total = 1
        if isinstance(node, yaml.SequenceNode):
            total += sum(size(child) for child in node.value)
        elif isinstance(node, yaml.MappingNode):
            total += sum(size(k) + size(v) for k, v in node.value)
        sizes[id(node)] = total
        if total > MAX_NODES:
            raise _Refused(node.start_mark, f"expands to more than {MAX_NODES} values "
                           "(aliases repeated inside aliases?); refusing before expanding it")
        return total

    if root is not None:
        size(root)


def load_yaml(text: str, source: str | Path) -> Any:
    """Parse one YAML document; any problem is an InputError naming `source` and the line."""
    with reading(source):
        try:
            return yaml.load(text, Loader=StrictLoader)  # noqa: S506 — StrictLoader is a SafeLoader
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f"line {mark.line + 1}" if mark is not None else None
            problem = getattr(exc, "problem", None) or shorten(str(exc), 120)
            raise InputError(source, where, f"expected valid YAML ({problem})") from None


def read_yaml(path: str | Path) -> Any:
    from pvt_app.boundary import read_text

    return load_yaml(read_text(path), path)
