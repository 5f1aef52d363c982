"""Sessions (pvt-session/1) and the settings file: strict on load, atomic on save."""

from __future__ import annotations

import json

import pytest

from pvt_app.errors import InputError
from pvt_app.planning.run import run_planner
from pvt_app.site import load_site
from pvt_app.state.session import SavedPlan, Session, read_session_file, save_session, session_from_dict
from pvt_app.state.settings import Settings, load_settings, save_settings, settings_path
from pvt_app.world import build_world
from pvt_app.world.instance import world_instance


@pytest.fixture(scope="module")
def inst():
    return world_instance(build_world(load_site("simple-pit")))


def test_round_trip(tmp_path, inst):
    plan = run_planner("greedy", inst).plan
    session = Session("sites/simple-pit.yaml", (SavedPlan("greedy", plan, 0.1, ""),), 0, 3)
    path = save_session(tmp_path / "s.json", session, inst)
    back = session_from_dict(read_session_file(path), inst, str(path))
    assert back.plans[0].plan.stops == plan.stops
    assert (back.selected, back.rehearsal_step, back.site) == (0, 3, "sites/simple-pit.yaml")


@pytest.mark.parametrize("change, key", [
    ({"format": "pvt-session/2"}, "format"),
    ({"selectd": 0}, "selectd"),
    ({"rehearsal_step": -1}, "rehearsal_step"),
])
def test_bad_files_name_the_key(tmp_path, change, key):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"format": "pvt-session/1", "site": "x.yaml", **change}))
    with pytest.raises(InputError) as err:
        read_session_file(path)
    assert key in err.value.message and "pvt-session/1" in err.value.message


def test_plan_for_another_instance_is_refused(tmp_path, inst):
    plan = run_planner("greedy", inst).plan
    doc = {"format": "pvt-session/1", "site": "x.yaml", "selected": None,
           "plans": [{"label": "g", "plan": {"format": "pvt-plan/1", "instance_hash": "0" * 16, "stops": []}}]}
    with pytest.raises(InputError, match="instance_hash"):
        session_from_dict(doc, inst, "s.json")
    doc["plans"][0]["plan"] = {"stops": [{"division": 0, "position": 99}]}
    with pytest.raises(InputError, match="position"):
        session_from_dict(doc, inst, "s.json")
    doc["plans"] = []
    doc["selected"] = 2
    with pytest.raises(InputError, match="selected"):
        session_from_dict(doc, inst, "s.json")
    assert plan.stops  # the greedy plan was real


def test_settings_follow_xdg_and_keep_recent_first(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    assert settings_path() == tmp_path / "pvt" / "settings.json"
    assert load_settings() == Settings()
    s = Settings().with_recent_site("a.yaml").with_recent_site("b.yaml").with_recent_site("a.yaml")
    save_settings(s)
    back = load_settings()
    assert [p.rsplit("/", 1)[-1] for p in back.recent_sites] == ["a.yaml", "b.yaml"]
    settings_path().write_text('{"format": "pvt-settings/1", "recent": []}')
    with pytest.raises(InputError, match="recent"):
        load_settings()
