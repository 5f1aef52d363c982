"""A third-party rover driver and reconstructor, installed as a distribution, go through
`pvt simulate`, `pvt reconstruct` and `pvt experiment planned-vs-random` with no change to
the core (issue 11); one experiment builds its world once.

"Installed" is real: a module and a `*.dist-info` with an `entry_points.txt` declaring it in
the `pvt_app` group, on a temporary `sys.path` entry — what `pip install` leaves behind — and
the command line's default host finds it by entry point like any plugin.
"""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest

import pvt_app.plugins
import pvt_app.world
import pvt_app.world.build
from pvt_app.cli import main

MODULE = "pvt_survey_test"

PLUGIN = '''
"""A surveyor's tripod (takes flat pictures anywhere, knows the ground it stands on) and an
"oracle" reconstructor that returns points on the run's truth mesh."""

from pathlib import Path

import numpy as np
import trimesh

from pvt_app.files.atomic import write_bytes_atomic, write_json_atomic
from pvt_app.hookspecs import hookimpl
from pvt_app.optwind.contract import Option
from pvt_app.recon.plyio import write_points_ply
from pvt_app.rover.camera import look_at
from pvt_app.rover.contract import RENDER_VIEW, TRUTH_MESH
from pvt_app.rover.types import Arrival, Capture, DriverStatus, mat3, vec3

__version__ = "1.0"


class Tripod:
    def __init__(self, mission):
        self.mission, self.clock, self.images = mission, 0.0, 0
        self.truth = Path(mission.run_dir) / "truth.ply"  # the run layout's name for it
        write_bytes_atomic(self.truth, mission.world.model.mesh.export(file_type="ply"))

    def describe(self):
        return {"operator": "surveyor"}

    def drive(self, leg):
        self.clock = leg.planned_arrival_s
        return Arrival(leg.stop, leg.to_position, self.clock, leg.goal)

    def capture(self, view):
        self.clock = max(self.clock, view.not_before_s)
        return self.render_view(view)

    def render_view(self, view):
        self.images += 1
        cam = self.mission.camera
        grey = np.full((cam.height, cam.width), 90 + 10 * (view.face % 5), np.uint8)
        return Capture(view.stop, view.position, view.face, view.not_before_s, view.camera_center,
                       mat3(look_at(view.camera_center, view.target)), grey, None)

    def truth_mesh(self):
        return self.truth

    def status(self):
        return DriverStatus("ready", self.clock, None, self.images)

    def close(self):
        pass


class TripodPlugin:
    name = "survey"
    description = "a surveyor's tripod"
    options = (Option("workers", int, 1, "ignored"),)
    capabilities = (RENDER_VIEW, TRUTH_MESH)

    def open(self, mission):
        return Tripod(mission)


class Oracle:
    name = "oracle"

    def reconstruct(self, run_dir, out_dir, **options):
        meta = __import__("json").loads((Path(run_dir) / "run.json").read_text())
        mesh = trimesh.load(Path(run_dir) / meta["truth"], force="mesh")
        points, _ = trimesh.sample.sample_surface_even(mesh, 4000, seed=0)
        write_points_ply(Path(out_dir) / "points.ply", np.asarray(points))
        images = options.get("images") or []
        result = {"status": "ok", "route": options.get("route", "sfm"), "input_images": len(images),
                  "registered_images": len(images), "points": len(points), "seconds": 0.0, "images": []}
        write_json_atomic(Path(out_dir) / "recon.json", result)
        return result


@hookimpl
def pvt_register_rover_drivers(register):
    register(TripodPlugin())


@hookimpl
def pvt_register_reconstructors(register):
    register(Oracle())
'''


@pytest.fixture
def installed(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """The plugin installed on a fresh sys.path entry; the default host made anew."""
    site = tmp_path / "site-packages"
    (site / f"{MODULE}-1.0.dist-info").mkdir(parents=True)
    (site / f"{MODULE}.py").write_text(textwrap.dedent(PLUGIN))
    (site / f"{MODULE}-1.0.dist-info" / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: pvt-survey-test\nVersion: 1.0\n")
    (site / f"{MODULE}-1.0.dist-info" / "entry_points.txt").write_text(f"[pvt_app]\nsurvey = {MODULE}\n")
    monkeypatch.syspath_prepend(str(site))
    monkeypatch.setattr(pvt_app.plugins, "_default", None)
    monkeypatch.delitem(__import__("sys").modules, MODULE, raising=False)
    return tmp_path


@pytest.fixture
def world_builds(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Every world build, by site name, wherever it is called from."""
    builds: list[str] = []
    real = pvt_app.world.build.build_world

    def counting(loaded):  # type: ignore[no-untyped-def]
        builds.append(loaded.site.name)
        return real(loaded)

    monkeypatch.setattr(pvt_app.world.build, "build_world", counting)
    monkeypatch.setattr(pvt_app.world, "build_world", counting)
    return builds


def test_the_plugin_is_found_by_its_entry_point(installed, capsys):
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    assert "survey (survey)" in out and "oracle (survey)" in out


def test_simulate_and_reconstruct_run_through_a_third_party_driver_and_reconstructor(installed, capsys):
    assert main(["demo", "--out", str(installed)]) == 0
    plan = installed / "simple-pit.plan.json"
    run = installed / "run"
    assert main(["simulate", str(plan), "--site", "simple-pit", "-o", str(run), "--driver", "survey",
                 "--pixels", "40x30", "-q"]) == 0
    meta = json.loads((run / "run.json").read_text())
    assert meta["driver"] == "survey" and meta["operator"] == "surveyor" and meta["status"] == "complete"
    assert meta["truth"] == "truth.ply" and (run / "truth.ply").is_file()  # from the truth_mesh capability
    n_views = sum(len(s["faces"]) for s in json.loads(plan.read_text())["stops"])
    assert meta["images"] == n_views
    capsys.readouterr()
    assert main(["reconstruct", str(run), "--reconstructor", "oracle", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["status"] == "ok" and (run / "model" / "points.ply").is_file()


def test_the_experiment_runs_on_them_and_builds_its_world_once(installed, world_builds, capsys):
    out = installed / "experiment.json"
    assert main(["experiment", "planned-vs-random", "simple-pit", "--driver", "survey", "--reconstructor",
                 "oracle", "--trials", "1", "--pixels", "40x30", "--workdir", str(installed / "work"),
                 "--json", "-o", str(out)]) == 0
    assert world_builds == ["simple-pit"]
    result = json.loads(out.read_text())
    assert result["driver"] == "survey" and result["reconstructor"] == "oracle"
    planned = result["planned"]
    assert planned["faces_targeted"] > 0 and planned["sfm_failures"] == 0
    # the oracle's points lie on the truth the tripod gave: every targeted face is reconstructed
    assert planned["faces_reconstructed"] == planned["faces_targeted"]
    assert result["random"]["pairs"] == planned["pairs"]  # one random pair per face (--trials 1)


def test_a_driver_without_the_capabilities_is_refused_in_one_line(installed, capsys, monkeypatch):
    plugin = __import__(MODULE)
    monkeypatch.setattr(plugin.TripodPlugin, "capabilities", ())
    assert main(["experiment", "planned-vs-random", "simple-pit", "--driver", "survey", "--reconstructor",
                 "oracle", "--trials", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "'survey'" in err and "render_view (render a view that is not in the plan)" in err
    assert "truth_mesh (the truth mesh to score against)" in err


def test_bench_recon_reuses_its_pictures_only_for_the_same_site_files(installed, tmp_path):
    from pvt_app.recon.bench import bench_recon
    from pvt_app.world import open_world

    site = tmp_path / "simple-pit.yaml"
    site.write_text((Path(__file__).resolve().parents[1] / "sites" / "simple-pit.yaml").read_text())
    work = tmp_path / "bench"

    def rendered_key() -> tuple[str, int]:
        bench_recon(open_world(site), [2], "40x30", workdir=str(work), driver="survey", reconstructor="oracle")
        meta = json.loads((work / "run" / "run.json").read_text())
        return meta["product_key"], (work / "run" / "capture.jsonl").stat().st_mtime_ns

    key, written = rendered_key()
    assert rendered_key() == (key, written)  # the same site: the pictures are reused, not rewritten
    site.write_text(site.read_text() + "\n# edited\n")
    new_key, rewritten = rendered_key()
    assert new_key != key and rewritten != written
