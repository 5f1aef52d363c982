"""Edit a site file in place: validate every change through the site schema, save back to
YAML keeping the user's comments and layout (ruamel.yaml round trip).

`SiteDraft` holds the file's text as a round-trip document plus the plain values being
edited; `set_text(key, text)` applies what a person typed and returns what is wrong with
the whole site afterwards, keyed by field (the schema in `schema.py` is the one source of
truth; nothing is checked twice here).
"""

from __future__ import annotations

import copy
import io
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from pvt_app.errors import InputError
from pvt_app.files.atomic import write_text_atomic
from pvt_app.site.schema import Site

Key = tuple[str, ...]
_UNION_TAGS = {"synthesize", "ring", "grid", "list", "vector", "components"}


@dataclass(frozen=True)
class FormField:
    key: Key
    label: str
    help: str


def _f(dotted: str, label: str, help: str) -> FormField:
    return FormField(tuple(dotted.split(".")), label, help)


#: The fields the app's site form shows, in order, grouped by their first key.
FORM_FIELDS: tuple[FormField, ...] = (
    _f("name", "name", "site name (used in file names)"),
    _f("description", "description", "one line shown in lists"),
    _f("location.lat_deg", "latitude (°)", "-90 … 90"),
    _f("location.lon_deg", "longitude (°)", "east positive"),
    _f("location.elevation_m", "elevation (m)", ""),
    _f("mission.start", "start (UTC)", "ISO-8601, for the SPICE sun; empty for none"),
    _f("mission.start_after_sunrise", "start after sunrise", "duration, e.g. 20h (analytic sun)"),
    _f("mission.duration", "duration", "e.g. 314h, 1.5d"),
    _f("mission.divisions", "divisions", "time divisions over the mission, ≥ 1"),
    _f("rover.speed_mps", "speed (m/s)", "> 0"),
    _f("rover.division_distance_m", "distance per division (m)", "empty: no limit"),
    _f("rover.total_distance_m", "total distance (m)", "empty: no limit"),
    _f("rover.min_approach_m", "min approach (m)", "keep-out margin around the pit"),
    _f("rover.start", "start position", "position index"),
    _f("rover.end", "end position", "position index; empty: anywhere"),
    _f("rover.time_budget", "time budget", "duration; empty: the mission"),
    _f("rover.service_time", "service time per image", "duration, e.g. 60s"),
    _f("camera.fov_deg", "field of view (°)", "[horizontal, vertical]"),
    _f("camera.pixels", "pixels", "[width, height]"),
    _f("camera.height_m", "camera height (m)", "above the ground"),
    _f("camera.target_resolution_m", "target resolution (m)", "empty: none"),
    _f("thresholds", "thresholds", "a preset name (section-3.3, …) or a mapping {view_max_deg: 43, …}"),
    _f("scores.step", "score per view", "> 0"),
    _f("scores.cap", "score cap per face", "> 0"),
    _f("failure.lambda_t_per_h", "failure rate per hour", "≥ 0"),
    _f("failure.lambda_d_per_m", "failure rate per metre", "≥ 0"),
)


def _rt_yaml():  # type: ignore[no-untyped-def]
    from ruamel.yaml import YAML

    rt = YAML(typ="rt")
    rt.preserve_quotes = True
    rt.width = 4096
    return rt


def parse_value(text: str) -> Any:
    """What a person typed in a field, as YAML: '' → None (key removed), '2h' stays a string."""
    text = text.strip()
    if not text:
        return None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def show_value(value: Any) -> str:
    """A value as a person would type it back."""
    if value is None:
        return ""
    if isinstance(value, (list, dict)):
        return yaml.safe_dump(value, default_flow_style=True, width=4096).strip()
    return str(value)


def _get(tree: dict[str, Any], key: Key) -> Any:
    node: Any = tree
    for part in key:
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def _set(tree: Any, key: Key, value: Any, new_map: Any = dict) -> None:
    node = tree
    for part in key[:-1]:
        if not isinstance(node.get(part), dict):
            node[part] = new_map()
        node = node[part]
    if value is None:
        node.pop(key[-1], None)
    else:
        node[key[-1]] = value


class SiteDraft:
    """A site file being edited. `errors` maps a field key (or () for the whole site) to
    what the schema says is wrong."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        from pvt_app.boundary import read_text
        from pvt_app.files.yamlload import load_yaml

        text = read_text(self.path)
        self.plain: dict[str, Any] = load_yaml(text, self.path)
        if not isinstance(self.plain, dict):
            raise InputError(self.path, None, "expected a mapping of site settings at the top level")
        self.doc = _rt_yaml().load(text)
        self.edited: set[Key] = set()
        self.errors: dict[Key, str] = self.validate()

    def text(self, key: Key) -> str:
        return show_value(_get(self.plain, key))

    def set_text(self, key: Key, text: str) -> dict[Key, str]:
        """Apply a typed value; return (and keep) the errors of the whole site."""
        _set(self.plain, key, parse_value(text))
        self.edited.add(key)
        self.errors = self.validate()
        return self.errors

    @property
    def dirty(self) -> bool:
        return bool(self.edited)

    def validate(self) -> dict[Key, str]:
        try:
            Site.model_validate(copy.deepcopy(self.plain))
        except ValidationError as exc:
            return _errors_by_field(exc)
        return {}

    def error_for(self, key: Key) -> str:
        """The error of a field, including one reported for a key inside it."""
        for where, message in self.errors.items():
            if where[: len(key)] == key:
                return message
        return ""

    def yaml_text(self) -> str:
        from ruamel.yaml.comments import CommentedMap, CommentedSeq

        for key in sorted(self.edited):
            value = copy.deepcopy(_get(self.plain, key))
            if isinstance(value, list):
                seq = CommentedSeq(value)
                seq.fa.set_flow_style()
                value = seq
            _set(self.doc, key, value, CommentedMap)
        out = io.StringIO()
        _rt_yaml().dump(self.doc, out)
        return out.getvalue()

    def save(self, path: str | Path | None = None) -> Path:
        """Write the site (atomically) keeping comments; refused while the site is invalid."""
        if self.errors:
            key, message = next(iter(self.errors.items()))
            raise InputError(self.path, ".".join(key) or None, f"not saved: {message}")
        target = Path(path) if path is not None else self.path
        write_text_atomic(target, self.yaml_text())
        self.path, self.edited = target, set()
        return target


def _errors_by_field(exc: ValidationError) -> dict[Key, str]:
    out: dict[Key, str] = {}
    for err in exc.errors():
        loc = tuple(str(p) for p in err["loc"] if p not in _UNION_TAGS and not str(p).startswith("function-"))
        loc = tuple(p for p in loc if not p.isdigit())
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            msg = "unknown key (check the spelling; see docs/sites.md)"
        elif err["type"] not in ("missing", "value_error"):
            msg = f"{msg}, got {err.get('input')!r}"
        out.setdefault(loc, msg)
    return out
