"""The view-overlap section (overlap/1) of an instance and the model term on hand-made plans."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy import sparse

from pvt_app.errors import InputError
from pvt_app.optwind.instance import instance_from_dict
from pvt_app.optwind.overlap import OverlapGraph, Picture, model_value, with_views_per_face
from pvt_app.optwind.plan import Plan, Stop
from pvt_app.testing import grid_instance
from pvt_app.world.overlap import face_samples, overlap_links

LIT = (0.0, 0.0)


def toy(sun_rows=((LIT, LIT),), **kw):
    """Five positions (0 sees nothing); faces 0 and 1. Position 1 and 2 see face 0 at 0° and
    30° (a §3.3 pair), positions 3 and 4 see face 1 likewise."""
    view = [[None, None], [(0.0, 0.0), None], [(30.0, 0.0), None], [None, (0.0, 0.0)], [None, (30.0, 0.0)]]
    dist = np.ones((5, 5)) - np.eye(5)
    return grid_instance(view, [list(r) for r in sun_rows], dist, **kw)


def with_overlap(inst, views, links, min_overlap=0.5):
    doc = inst.to_json()
    doc["view_overlap"] = {"format": "overlap/1", "min_overlap": min_overlap,
                           "views": views, "links": links}
    return instance_from_dict(doc)


#: views (1, 0) (2, 0) (3, 1) (4, 1); face 0's pair linked, 2–3 bridges the faces; 3–4 not linked
VIEWS = [[1, 0], [2, 0], [3, 1], [4, 1]]
LINKS = [[0, 1, 0.9], [1, 2, 0.6]]


def test_absent_section_leaves_instance_and_hash_as_they_were():
    inst = toy()
    doc = inst.to_json()
    assert "view_overlap" not in doc
    again = instance_from_dict(json.loads(json.dumps(doc)))
    assert again.hash == inst.hash
    assert with_overlap(inst, VIEWS, LINKS).hash != inst.hash


def test_section_round_trips_through_json_and_the_strict_loader():
    inst = with_overlap(toy(), VIEWS, LINKS)
    doc = json.loads(json.dumps(inst.to_json()))
    back = instance_from_dict(doc)
    assert back.hash == inst.hash
    assert back.spec.view_overlap == inst.spec.view_overlap
    assert back.spec.view_overlap.links[1] == (1, 2, 0.6)


@pytest.mark.parametrize("change, key", [
    (lambda s: s.update(format="overlap/9"), "view_overlap.format"),
    (lambda s: s.update(colour="red"), "view_overlap.colour"),
    (lambda s: s["links"].append([2, 1, 0.5]), "view_overlap.links[2]"),
    (lambda s: s["views"].append([9, 0]), "view_overlap.views[4]"),
    (lambda s: s["links"].append([0, 3, 1.5]), "view_overlap.links[2][2]"),
])
def test_malformed_section_is_refused_in_one_line_naming_the_key(change, key):
    doc = with_overlap(toy(), VIEWS, LINKS).to_json()
    change(doc["view_overlap"])
    with pytest.raises(InputError) as err:
        instance_from_dict(doc, "x.json")
    text = str(err.value)
    assert "\n" not in text and key in text, text


def test_components_and_sections_of_hand_made_pictures():
    g = OverlapGraph(with_overlap(toy(), VIEWS, LINKS))
    assert g.section_of[0] == g.section_of[1]  # the 2–3 link joins the faces
    pics = [Picture(0, 1, 0), Picture(0, 2, 0), Picture(0, 3, 1), Picture(0, 4, 1)]
    comps = sorted(sorted(c) for c in g.components(pics))
    assert comps == [[0, 1, 2], [3]]
    report = g.report(pics)
    assert (report.pictures, report.components, report.excess) == (4, 2, 1)
    assert report.sections[0].faces == (0, 1) and report.sections[0].components == 2
    assert report.term(0.75) == -0.75
    # the same view twice is one picture site: linked without a listed link
    assert g.linked(Picture(0, 4, 1), Picture(0, 4, 1))


def test_pictures_link_only_within_the_relative_illumination_limit():
    # two divisions whose sun differs by 20° on both faces; Table 7.1-like 15° limit
    sun = ((LIT, LIT), ((20.0, 0.0), (20.0, 0.0)))
    th = {"angle_mode": "vector", "view_max_deg": 45, "illumination_deg": [0, 90], "relative_view_deg": [20, 45],
          "relative_illumination_max_deg": 15}
    g = OverlapGraph(with_overlap(toy(sun, thresholds=th), VIEWS, LINKS))
    assert g.linked(Picture(0, 1, 0), Picture(0, 2, 0))
    assert not g.linked(Picture(0, 1, 0), Picture(1, 2, 0))
    g_loose = OverlapGraph(with_overlap(toy(sun), VIEWS, LINKS))  # §3.3: no limit
    assert g_loose.linked(Picture(0, 1, 0), Picture(1, 2, 0))


def test_the_picture_matrix_is_the_linked_rule_for_every_lit_picture():
    # three divisions: the sun 10° then 25° away from the first; face 1 unlit in the last
    sun = ((LIT, LIT), ((10.0, 0.0), (10.0, 0.0)), ((25.0, 0.0), None))
    th = {"angle_mode": "vector", "view_max_deg": 45, "illumination_deg": [0, 90],
          "relative_view_deg": [20, 45], "relative_illumination_max_deg": 15}
    g = OverlapGraph(with_overlap(toy(sun, thresholds=th), VIEWS, LINKS))
    m = g.picture_matrix.toarray()
    V = len(VIEWS)
    for a in range(3 * V):
        for b in range(3 * V):
            if a == b:
                continue
            pa = Picture(a // V, *VIEWS[a % V])
            pb = Picture(b // V, *VIEWS[b % V])
            lit = all(np.isfinite(g.inst.sun_xy[p.division, p.face, 0]) for p in (pa, pb))
            assert m[a, b] == (lit and g.linked(pa, pb)), (pa, pb)
    assert m.any()


def test_model_value_of_hand_made_plans():
    inst = with_overlap(toy(), VIEWS, LINKS)
    everything = Plan(tuple(Stop(p, (f,)) for p, f in ((1, 0), (2, 0), (3, 1), (4, 1))))
    connected = Plan(tuple(Stop(p, (f,)) for p, f in ((1, 0), (2, 0), (3, 1))))
    a, b = model_value(inst, everything), model_value(inst, connected)
    assert (a.J_k, a.report.excess, a.value) == (2.0, 1, 1.0)
    assert (b.J_k, b.report.excess, b.value) == (1.5, 0, 1.5)


def test_k_views_value_counts_distinct_paired_views_up_to_k():
    from pvt_app.optwind.overlap import k_views_value
    from pvt_app.optwind.value import score_plan

    # face 0 from positions 1 (0°) and 2 (30°); the same view at position 1 again
    inst = toy()
    plans = [((1, 0), (2, 0)), ((1, 0), (1, 0), (2, 0)), ((1, 0), (2, 0), (1, 0)), ((3, 1), (1, 0), (4, 1))]
    for stops in plans:
        plan = Plan(tuple(Stop(p, (f,)) for p, f in stops))
        assert k_views_value(inst, plan, 2) == score_plan(inst, plan).J  # k = 2: the thesis J
    again = Plan(tuple(Stop(p, (f,)) for p, f in ((1, 0), (2, 0), (1, 0))))
    assert k_views_value(inst, again, 3) == 1.0  # the repeat earns nothing
    assert model_value(with_overlap(inst, VIEWS, LINKS), again, views_per_face=3).J_k == 1.0


def test_views_per_face_raises_the_caps_only():
    inst = toy(step=0.5, cap=1.0)
    three = with_views_per_face(inst, 3)
    assert list(three.cap) == [1.5, 1.5] and list(three.step) == [0.5, 0.5]
    assert with_views_per_face(inst, None) is inst


def test_model_term_needs_the_section():
    from pvt_app.errors import PlanError

    with pytest.raises(PlanError, match="view_overlap"):
        OverlapGraph(toy())


# -- the world's links on a hand-made footprint table --------------------------------------

def test_links_from_footprints_are_the_hand_computed_ones():
    """Two unit faces side by side, 4 × 4 cells each (x 0..2, z 0..1, facing -y). View 0
    holds face 0; view 1 faces 0 and 1 (shares all of view 0's 16 cells: overlap 1); view 2
    face 1 only (nothing in common with view 0); view 3 holds face 0 but its camera is 40°
    away from view 0's as seen from face 0's centre."""
    from pvt_app.geometry.faces import FaceSet

    corners = np.array([[[x, 0, 0], [x + 1, 0, 0], [x + 1, 0, 1], [x, 0, 1]] for x in (0.0, 1.0)])
    faces = FaceSet.from_quads(corners, np.array([[0.0, -1.0, 0.0]] * 2))
    pts, _, area, face = face_samples(faces)
    assert np.isclose(area.sum(), 2.0) and len(pts) == 32
    rows = np.array([face == 0, np.ones(32, bool), face == 1, face == 0])
    c0 = np.array([0.5, 0.0, 0.5])
    far = 10.0
    turned = c0 + far * np.array([np.sin(np.radians(40)), -np.cos(np.radians(40)), 0.0])
    cams = np.array([c0 + [0, -far, 0], c0 + [0, -far, 0], c0 + [1, -far, 0], turned])
    links = overlap_links(sparse.csr_matrix(rows.astype(float)), area, pts, cams, 15.0, 0.5)
    pairs = {(i, j): r for i, j, r in links}
    assert pairs[(0, 1)] == 1.0  # all of the smaller footprint is shared
    assert pairs[(1, 2)] == 1.0
    assert (0, 2) not in pairs  # no common area
    assert (0, 3) not in pairs and (1, 3) not in pairs  # 40° apart: over the 15° ceiling
    wide = {(i, j) for i, j, _ in overlap_links(sparse.csr_matrix(rows.astype(float)), area, pts, cams, 45.0, 0.5)}
    assert (0, 3) in wide
    # view 0's 16 cells are half of view 1's 32, but all of the smaller footprint: 1.0 links
    strict = {(i, j) for i, j, _ in overlap_links(sparse.csr_matrix(rows.astype(float)), area, pts, cams, 15.0, 1.0)}
    assert (0, 1) in strict
