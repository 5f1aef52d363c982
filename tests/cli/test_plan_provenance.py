"""A plan file records the site it was made for and its start (`made_for`), so the commands
that read a plan need no `--site` and refuse a plan for another site; older plan files
(without `made_for`) still load as before; `pvt rehearse --run` refuses a run of another plan
(issue 17, provenance)."""

from __future__ import annotations

import json
import shutil

import pytest

from pvt_app.cli import main
from pvt_app.optwind.provenance import plan_digest
from pvt_app.site.provenance import made_for, site_digest, site_files


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    out = tmp_path_factory.mktemp("plans")
    assert main(["plan", "simple-pit", "--planner", "greedy", "--start", "2", "-o", str(out / "p.json")]) == 0
    return out / "p.json"


def test_the_plan_file_records_its_site_and_start(planned, sites_dir):
    doc = json.loads(planned.read_text())
    rec = doc["made_for"]
    assert rec["start"] == 2 and rec["site"]["name"] == "simple-pit"
    assert rec["site"]["file"] == str((sites_dir / "simple-pit.yaml").resolve())
    assert rec["site"]["sha256"] == site_digest(sites_dir / "simple-pit.yaml") == made_for("simple-pit", 2)["site"]["sha256"]


def test_commands_take_the_site_and_start_from_the_plan(planned, tmp_path, capsys):
    capsys.readouterr()
    assert main(["rehearse", str(planned)]) == 0
    without = capsys.readouterr().out
    assert main(["rehearse", str(planned), "--site", "simple-pit", "--start", "2"]) == 0
    assert capsys.readouterr().out == without  # the same day: same site, same start
    assert main(["report", str(planned), "-o", str(tmp_path / "r")]) == 0
    assert (tmp_path / "r" / "timestrip.png").is_file()


def test_a_plan_for_another_site_is_refused_in_one_line(planned, capsys):
    capsys.readouterr()
    assert main(["rehearse", str(planned), "--site", "pit-24"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "made_for.site" in err and "simple-pit" in err and str(planned) in err


def test_a_copy_of_the_site_elsewhere_is_the_same_site(planned, tmp_path, sites_dir, capsys):
    copy = tmp_path / "copy.yaml"
    shutil.copy(sites_dir / "simple-pit.yaml", copy)
    for f in site_files(sites_dir / "simple-pit.yaml")[1:]:  # files it names come along
        shutil.copy(f, tmp_path / f.name)
    assert main(["rehearse", str(planned), "--site", str(copy)]) == 0


def test_older_plan_files_still_load(planned, tmp_path, capsys):
    doc = json.loads(planned.read_text())
    del doc["made_for"]  # as written before the record existed
    old = tmp_path / "old.json"
    old.write_text(json.dumps(doc))
    capsys.readouterr()
    assert main(["rehearse", str(old), "--start", "2"]) == 0  # the default site, as before
    assert "end of the day" in capsys.readouterr().out


def test_rehearse_refuses_a_run_of_another_plan(planned, tmp_path, capsys):
    from pvt_app.optwind.plan import load_plan
    from pvt_app.planning.run import run_planner, with_start
    from pvt_app.site import load_site
    from pvt_app.world import build_world
    from pvt_app.world.instance import world_instance

    inst = with_start(world_instance(build_world(load_site("simple-pit"))), 2)
    other = run_planner("tointrep", inst).plan
    run = tmp_path / "run"
    run.mkdir()
    (run / "capture.jsonl").write_text("")
    (run / "run.json").write_text(json.dumps({"format": "pvt-run/1", "plan_sha256": plan_digest(other, inst)}))
    capsys.readouterr()
    assert main(["rehearse", str(planned), "--run", str(run)]) == 2
    assert "executed another plan" in capsys.readouterr().err
    (run / "run.json").write_text(json.dumps({"format": "pvt-run/1",
                                              "plan_sha256": plan_digest(load_plan(planned, inst), inst)}))
    assert main(["rehearse", str(planned), "--run", str(run)]) == 0


def test_simulate_takes_the_start_from_the_plan(planned, tmp_path, capsys):
    """A plan made with `--start 2` is simulated from position 2 without repeating it (the
    instance hash would not match the default start's)."""
    capsys.readouterr()
    assert main(["simulate", str(planned), "-o", str(tmp_path / "run"), "--pixels", "32x24", "--quiet"]) == 0
    assert capsys.readouterr().out.startswith("complete:")
    run = json.loads((tmp_path / "run" / "run.json").read_text())
    assert run["plan_sha256"] == plan_digest_of(planned)


def plan_digest_of(path):
    from pvt_app.optwind.plan import load_plan
    from pvt_app.planning.run import with_start
    from pvt_app.world.project import open_world

    inst = with_start(open_world("simple-pit").instance, 2)
    return plan_digest(load_plan(path, inst), inst)
