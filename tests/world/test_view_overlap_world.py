"""The world writes the view-overlap section only when the site asks, and what it writes
follows the footprint rules (pvt_app/world/overlap.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from pvt_app.optwind.overlap import OverlapGraph
from pvt_app.site.loader import load_site
from pvt_app.world.build import build_world
from pvt_app.world.instance import world_instance

SITES = Path(__file__).resolve().parents[2] / "sites"


def _site(tmp_path: Path, name: str, option) -> Path:
    data = yaml.safe_load((SITES / f"{name}.yaml").read_text())
    data["view_overlap"] = option
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_simple_pit_writes_the_section_when_asked_and_not_otherwise(tmp_path):
    plain = world_instance(build_world(load_site("simple-pit")))
    assert plain.spec.view_overlap is None
    world = build_world(load_site(_site(tmp_path, "simple-pit", {"min_overlap": 0.5})))
    inst = world_instance(world)
    spec = inst.spec.view_overlap
    assert spec is not None and spec.format == "overlap/1" and spec.min_overlap == 0.5
    # the views are exactly the visible (position, face) pairs
    assert sorted(map(tuple, spec.views)) == sorted(zip(*map(list, np.nonzero(world.visible))))
    assert spec.links and all(0.5 <= r <= 1.0 for _, _, r in spec.links)
    assert world_instance(build_world(load_site(_site(tmp_path, "simple-pit", {"write": False})))).spec.view_overlap is None
    assert inst.hash != plain.hash
    OverlapGraph(inst)  # the core reads what the world wrote


def test_a_higher_threshold_keeps_a_subset_of_the_links(tmp_path):
    low = world_instance(build_world(load_site(_site(tmp_path, "simple-pit", {"min_overlap": 0.3}))))
    high = world_instance(build_world(load_site(_site(tmp_path, "simple-pit", {"min_overlap": 0.8}))))
    lo = {(i, j) for i, j, _ in low.spec.view_overlap.links}
    hi = {(i, j) for i, j, _ in high.spec.view_overlap.links}
    assert hi < lo
