"""A driver written against the protocol alone (as a real rover's would be) runs a plan
through the executor into a valid run folder."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from pvt_app.hookspecs import hookimpl
from pvt_app.optwind.contract import Option
from pvt_app.optwind.plan import load_plan, plan_to_dict
from pvt_app.planning.run import run_planner
from pvt_app.plugins import PluginHost
from pvt_app.rover.camera import look_at
from pvt_app.rover.execute import simulate
from pvt_app.rover.runlog import read_colmap_images, read_run
from pvt_app.rover.types import (
    Arrival,
    Capture,
    DriverStatus,
    Fault,
    Leg,
    RoverFault,
    RoverMission,
    View,
    mat3,
)
from pvt_app.world import open_world


class Tripod:
    """Carried by hand: arrives when planned, takes grey pictures, loses the picture of
    face `drop` every time."""

    def __init__(self, mission: RoverMission) -> None:
        self.mission, self.clock, self.images = mission, 0.0, 0
        self.drop = mission.options["drop"]

    def describe(self) -> dict:
        return {"truth": None, "operator": "test"}

    def drive(self, leg: Leg) -> Arrival:
        self.clock = leg.planned_arrival_s
        return Arrival(leg.stop, leg.to_position, self.clock, leg.goal)

    def capture(self, view: View) -> Capture:
        if view.face == self.drop:
            raise RoverFault(Fault("image", view.stop, "lens cap on", view.face))
        self.clock = max(self.clock, view.not_before_s)
        self.images += 1
        r = look_at(view.camera_center, view.target)
        cam = self.mission.camera
        return Capture(view.stop, view.position, view.face, self.clock, view.camera_center, mat3(r),
                       np.full((cam.height, cam.width), 100, np.uint8))

    def status(self) -> DriverStatus:
        return DriverStatus("ready", self.clock, None, self.images)

    def close(self) -> None:
        pass


class TripodPlugin:
    name = "tripod"
    description = "a person with a tripod"
    options = (Option("drop", int, -1, "face whose pictures are lost"),)

    def open(self, mission: RoverMission) -> Tripod:
        return Tripod(mission)


class Registers:
    @hookimpl
    def pvt_register_rover_drivers(self, register) -> None:  # type: ignore[no-untyped-def]
        register(TripodPlugin())


def test_a_third_party_driver_fills_a_run_folder(tmp_path: Path) -> None:
    host = PluginHost(extra=(Registers(),))
    project = open_world("simple-pit", host)
    inst = project.instance
    plan = run_planner("greedy", inst).plan
    plan_path = tmp_path / "plan.json"
    plan_path.write_text(json.dumps(plan_to_dict(plan, inst)))
    plan = load_plan(plan_path, inst)
    drop = plan.stops[0].faces[0]
    outcome = simulate(project, plan, tmp_path / "run", plan_path=plan_path, driver_name="tripod",
                       pixels=(40, 30), options={"drop": drop})
    run = read_run(tmp_path / "run")
    lost = sum(f == drop for s in plan.stops for f in s.faces)
    assert outcome.status == "fault" and outcome.images == plan.n_views - lost
    assert run.meta["driver"] == "tripod" and run.meta["operator"] == "test"
    assert len(run.faults) == lost and all(f["message"] == "lens cap on" for f in run.faults)
    assert len(read_colmap_images(tmp_path / "run" / "poses" / "images.txt")) == outcome.images
    assert all(c["sun"] is None for c in run.captures)
