"""The documentation stays true to the code.

- Every hook in `pvt_app/hookspecs.py` has its own entry in `docs/plugins.md`, and every key
  a site file can hold (the site schema and the built-in plugins' config models) is named
  in `docs/sites.md`.
- The worked examples score as the documents say: the hand-written instances and plans of
  `docs/optwind.md`, the every-reason plan of `docs/guide.md`, the annotated site of
  `docs/sites.md`, and the plugin examples of `docs/plugins.md`.

Examples are fenced blocks preceded by an HTML comment such as `<!-- example-instance -->`.
"""

from __future__ import annotations

import inspect
import json
import re
import sys
import types
import typing
from pathlib import Path

import pytest
import yaml
from pvt_coarse_basic.meshfile import MeshFileConfig
from pvt_coarse_basic.prism import CylinderConfig, OutlineConfig
from pvt_sun_analytic import AnalyticSunConfig
from pvt_sun_spice import SpiceSunConfig
from pydantic import BaseModel

from pvt_app import hookspecs
from pvt_app.optwind.contract import PlanRequest
from pvt_app.optwind.instance import instance_from_dict
from pvt_app.optwind.plan import plan_from_dict
from pvt_app.optwind.value import PlanScore, achievable_max, j_max, score_plan
from pvt_app.plugins import PluginHost
from pvt_app.site import load_site
from pvt_app.site.schema import Site
from pvt_app.world import build_world
from pvt_app.world.instance import world_instance

DOCS = Path(__file__).resolve().parents[1] / "docs"
PLUGIN_CONFIGS = (CylinderConfig, OutlineConfig, MeshFileConfig, AnalyticSunConfig, SpiceSunConfig)


def doc(name: str) -> str:
    return (DOCS / name).read_text()


def block(text: str, marker: str) -> str:
    """The fenced block that follows `<!-- marker -->`."""
    m = re.search(r"<!--\s*" + re.escape(marker) + r"\s*-->\s*\n```[\w-]*\n(.*?)\n```", text, re.S)
    assert m, f"no fenced block marked <!-- {marker} -->"
    return m.group(1)


def backticked_words(text: str) -> set[str]:
    """Identifiers inside `code spans`: `rover.min_approach_m` gives rover and min_approach_m."""
    words: set[str] = set()
    for span in re.findall(r"`([^`\n]+)`", text):
        words.update(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", span))
    return words


# ---------------------------------------------------------------------------------------
# Every hook and every site key is documented


def hook_names() -> list[str]:
    return sorted(
        name for name, fn in inspect.getmembers(hookspecs, inspect.isfunction)
        if name.startswith("pvt_") and fn.__module__ == hookspecs.__name__
    )


def test_the_hookspecs_are_found():
    assert "pvt_register_planners" in hook_names() and len(hook_names()) >= 5


@pytest.mark.parametrize("hook", hook_names())
def test_every_hook_has_an_entry_in_the_plugin_guide(hook):
    assert re.search(rf"^### `{hook}`$", doc("plugins.md"), re.M), f"docs/plugins.md: no section for {hook}"


def nested_models(annotation: object) -> list[type[BaseModel]]:
    """BaseModel classes inside a field's type: through Optional, unions, Annotated, lists, tuples."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in typing.get_args(annotation) for m in nested_models(arg)]


def field_names(model: type[BaseModel], seen: set[type[BaseModel]] | None = None) -> set[str]:
    seen = set() if seen is None else seen
    if model in seen:
        return set()
    seen.add(model)
    names = set()
    for name, info in model.model_fields.items():
        names.add(name)
        for sub in nested_models(info.annotation):
            names |= field_names(sub, seen)
    return names


SITE_KEYS = sorted(field_names(Site) | {n for m in PLUGIN_CONFIGS for n in field_names(m)})


def test_the_site_walk_reaches_nested_and_plugin_keys():
    for key in ("lat_deg", "per_column", "distance_from_edge_m", "points", "path_edges",
                "relative_view_max_deg", "illumination_min_deg", "lambda_d_per_m",
                "radius_m", "points_m", "max_planarity", "solar_day"):
        assert key in SITE_KEYS


@pytest.mark.parametrize("key", SITE_KEYS)
def test_every_site_key_is_named_in_the_site_reference(key):
    assert key in backticked_words(doc("sites.md")), f"docs/sites.md does not name `{key}`"


# ---------------------------------------------------------------------------------------
# The hand-written instances and plans of docs/optwind.md score as stated

HEADER = re.compile(
    r"value (?P<value>[\d.]+)%\s+expected value (?P<expected>[\d.]+)%\s+"
    r"J (?P<J>[\d.]+) of J_max (?P<J_max>[\d.]+) \(achievable (?P<achievable>[\d.]+)\)\n"
    r"views (?P<views>\d+)\s+path (?P<path>[\d.]+) m\s+(?P<feasible>feasible|INFEASIBLE)"
)


def stated(score_block: str) -> dict[str, str]:
    m = HEADER.search(score_block)
    assert m, "the quoted score has no value/expected value/J line"
    return m.groupdict()


def assert_as_stated(score: PlanScore, claims: dict[str, str]) -> None:
    assert f"{score.value_pct:.1f}" == claims["value"]
    assert f"{score.expected_value_pct:.1f}" == claims["expected"]
    assert f"{score.J:g}" == claims["J"] and f"{score.J_max:g}" == claims["J_max"]
    assert f"{score.achievable_max:g}" == claims["achievable"]
    assert score.n_views == int(claims["views"]) and f"{score.path_length_m:.1f}" == claims["path"]
    assert score.feasible == (claims["feasible"] == "feasible"), score.violation


@pytest.mark.parametrize("prefix", ["example", "explicit"])
def test_optwind_examples_score_to_the_stated_value(prefix):
    text = doc("optwind.md")
    inst = instance_from_dict(json.loads(block(text, f"{prefix}-instance")), f"docs/optwind.md {prefix}")
    plan = plan_from_dict(json.loads(block(text, f"{prefix}-plan")), inst)
    assert_as_stated(score_plan(inst, plan), stated(block(text, f"{prefix}-score")))


def stop_reasons(score_block: str) -> list[list[tuple[int, float, str]]]:
    """Per stop row of a quoted score table: (face, earned, reason) for each view."""
    rows = []
    for line in score_block.splitlines():
        if re.match(r"^\d+\s+(div|node) ", line):
            rows.append([(int(f), float(e), r.strip())
                         for f, e, r in re.findall(r"(\d+): ([\d.]+) ([a-z ]+?)(?=;|\s{2,}|$)", line)])
    return rows


def test_the_guides_every_reason_plan_gives_each_reason(tmp_path):
    text = doc("guide.md")
    site = tmp_path / "reasons.yaml"
    site.write_text(block(text, "reasons-site"))
    inst = world_instance(build_world(load_site(site)))
    plan = plan_from_dict(json.loads(block(text, "reasons-plan")), inst)
    score = score_plan(inst, plan)
    quoted = block(text, "reasons-score")
    assert_as_stated(score, stated(quoted))
    got = [[(v.face, v.earned, v.reason) for v in s.views] for s in score.stops]
    assert got == stop_reasons(quoted)
    reasons = {r for stop in got for _, _, r in stop}
    assert {"not visible", "unlit", "too oblique", "illumination out of range", "pair angle out of range",
            "relative illumination out of range", "face complete"} <= reasons


def test_the_annotated_site_loads_and_builds_as_quoted(tmp_path):
    text = doc("sites.md")
    site = tmp_path / "bowl.yaml"
    site.write_text(block(text, "example-site"))
    data = yaml.safe_load(site.read_text())
    documented = set()
    for section in data.values():
        documented |= set(section) if isinstance(section, dict) else set()
    assert {"elevation_m", "start", "declination_deg", "per_column", "time_budget", "p_ratio"} <= documented
    world = build_world(load_site(site))
    inst = world_instance(world)
    quoted = re.search(r"\$ pvt world bowl\.yaml\n(.*?)\n```", text, re.S)
    assert quoted, "docs/sites.md: no quoted `pvt world bowl.yaml`"
    assert f"positions   {len(world.positions)}\n" in quoted.group(1)
    assert f"J_max       {j_max(inst):g}   (achievable ignoring routing: {achievable_max(inst):g})" in quoted.group(1)


# ---------------------------------------------------------------------------------------
# The plugin examples of docs/plugins.md work


def module_from_doc(marker: str, name: str, monkeypatch: pytest.MonkeyPatch) -> types.ModuleType:
    """The code block as an importable module (pydantic resolves annotations through sys.modules)."""
    module = types.ModuleType(name)
    monkeypatch.setitem(sys.modules, name, module)
    exec(compile(block(doc("plugins.md"), marker), f"docs/plugins.md <{marker}>", "exec"), module.__dict__)
    return module


def test_the_example_planner_registers_and_plans(monkeypatch):
    monkeypatch.setenv("PVT_BLOCK_PLUGINS", "pvt_planner_inorder")  # in case the real one is installed
    module = module_from_doc("plugin-module", "pvt_planner_inorder_doc", monkeypatch)
    host = PluginHost(extra=(module,))
    planner = host.registry("planners")["in-order"]
    assert host.problems == []
    inst = world_instance(build_world(load_site("simple-pit")))
    options = {o.name: o.default for o in planner.options}
    score = score_plan(inst, planner.plan(inst, PlanRequest(options=options)))
    assert score.feasible and score.J > 0
    pyproject = block(doc("plugins.md"), "plugin-pyproject")
    assert '[project.entry-points.pvt_app]\npvt_planner_inorder = "pvt_planner_inorder"' in pyproject


def test_the_example_command_and_plan_format_arrive_with_their_plugin(simple_pit_planned, tmp_path, monkeypatch,
                                                                       capsys):
    from pvt_app.cli import build_parser
    from pvt_app.export.formats import format_for, write_plan
    from pvt_app.optwind.plan import plan_to_dict

    module = module_from_doc("command-plugin", "pvt_waypoints_doc", monkeypatch)
    host = PluginHost(extra=(module,))
    world, inst, plan, _ = simple_pit_planned
    plan_file = tmp_path / "plan.json"
    plan_file.write_text(json.dumps(plan_to_dict(plan, inst)))
    args = build_parser(host).parse_args(["waypoints", "simple-pit", str(plan_file)])
    assert args.func(args) == 0 and host.problems == []
    printed = capsys.readouterr().out.splitlines()
    assert len(printed) == len(plan.stops) and printed[0].startswith("0 ")
    route = tmp_path / "route.wpt"
    assert format_for(route, None, host) == "waypoints"
    assert write_plan(plan, inst, world, route, "waypoints", host) == [route]
    assert route.read_text().splitlines() == printed
    bench = build_parser(host).parse_args(["bench", "waypoints"])
    assert bench.func(bench) == 0


def test_the_example_coarse_model_builds_its_site(tmp_path, monkeypatch):
    monkeypatch.setenv("PVT_BLOCK_PLUGINS", "pvt_coarse_cliff")
    module = module_from_doc("coarse-module", "pvt_coarse_cliff_doc", monkeypatch)
    site = tmp_path / "cliff.yaml"
    site.write_text(block(doc("plugins.md"), "coarse-site"))
    world = build_world(load_site(site, host=PluginHost(extra=(module,))))
    assert len(world.faces) == 8 and world.lit.any(axis=0).all()
