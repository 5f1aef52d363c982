"""The simulated rover: drives on the planner's schedule and renders the truth terrain.

Clock: a leg of d metres takes d / v_eff (v_eff = min(speed, D_div/Δ), as the schedule
rules say); the rover waits for a view's planned start; each picture takes the service
time. So capture times equal `score_plan`'s image start times. The sun for a picture is the
site's sun model evaluated at the exact capture time (not the division centre the planner
used).
"""

from __future__ import annotations

import re
import shutil
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from pvt_app.errors import InputError
from pvt_app.optwind.contract import Option
from pvt_app.rover.camera import look_at
from pvt_app.rover.contract import RENDER_VIEW, TRUTH_MESH
from pvt_app.rover.localisation import recorded_pose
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
    vec3,
)
from pvt_rover_sim.render import Renderer, Shading
from pvt_rover_sim.truth import TruthSpec, TruthTerrain, ply_bytes, truth_terrain, user_truth

FAULT_PATTERN = re.compile(r"^(drive|image)@(\d+)$")


def parse_fault(text: str | None) -> tuple[str, int] | None:
    """'drive@K' or 'image@K' (K a 0-based plan stop) → (kind, K)."""
    if not text:
        return None
    m = FAULT_PATTERN.match(text.strip())
    if not m:
        raise InputError(None, "--fault", f"expected drive@K or image@K (K a stop index), got {text!r}")
    return m.group(1), int(m.group(2))


class SimRover:
    name = "sim"
    description = "Simulated rover: ray-traced pictures of a rough, textured truth terrain (embree)."
    #: it renders any view and knows its truth terrain: what `pvt experiment` needs
    capabilities = (RENDER_VIEW, TRUTH_MESH)
    options = (
        Option("truth", str, "", "a truth mesh file (site metres) instead of the generated terrain"),
        Option("workers", int, 1, "render the run's pictures as tasks on a local Dask cluster of this many "
               "workers (or the cluster at $PVT_DASK_SCHEDULER); 1 renders them here, one by one",
               minimum=1, maximum=64),
        Option("fault", str, "", "inject a fault: drive@K (the drive to stop K fails) or image@K "
               "(the first picture at stop K is lost)"),
        Option("detail", float, 1.0, "truth mesh resolution relative to the default (edge = feature size / 150 / detail)",
               minimum=0.01, maximum=10.0),
        Option("boulders", int, -1, "boulders on the truth terrain (-1: the default for the feature)", minimum=-1),
        Option("ambient", float, 0.04, "ambient light, fraction of full scale", minimum=0.0, maximum=1.0),
        Option("noise_dn", float, 1.5, "sensor noise σ in 8-bit counts", minimum=0.0),
        Option("smooth", bool, False, "smooth shading (interpolated vertex normals) instead of flat"),
    )

    def open(self, mission: RoverMission) -> SimDriver:
        return SimDriver(mission)


def mission_truth(mission: RoverMission) -> TruthTerrain:
    """The truth terrain a run uses: the user's file, or the generated (cached) one."""
    opts = mission.options
    if opts.get("truth"):
        return user_truth(opts["truth"], mission.seed)
    boulders = opts.get("boulders", -1)
    spec = TruthSpec.for_model(mission.world.model, mission.world.positions,
                               boulders=None if boulders is None or boulders < 0 else int(boulders))
    detail = float(opts.get("detail", 1.0))
    if detail != 1.0:
        spec = replace(spec, edge_m=spec.edge_m / detail)
    return truth_terrain(mission.world.model, spec, mission.seed, site=mission.world.loaded)


class SimDriver:
    """One simulated run. `drive`/`capture` follow the `RoverDriver` protocol."""

    def __init__(self, mission: RoverMission) -> None:
        self.mission = mission
        self.fault_at = parse_fault(mission.options.get("fault"))
        self.truth = mission_truth(mission)
        opts = mission.options
        shading = Shading(ambient=float(opts.get("ambient", 0.04)), noise_dn=float(opts.get("noise_dn", 1.5)),
                          smooth_normals=bool(opts.get("smooth", False)))
        self.shading = shading
        self.workers = int(opts.get("workers", 1))
        self._renderer: Renderer | None = None
        self.service_s = float(mission.instance.rover.service_s)
        self.v_eff = float(mission.instance.v_eff)
        self.clock = 0.0
        self.position: int | None = int(mission.instance.spec.positions.start)
        self.images = 0
        self.state = "ready"
        self.last_fault: Fault | None = None
        self.lost_at: set[int] = set()
        self._write_truth(Path(mission.run_dir))
        self.tasks: Any = None
        self.prefetched: dict[tuple[int, int], list[tuple[float, Any]]] = {}
        if self.workers > 1:
            self._render_on_runner()

    def _render_on_runner(self) -> None:
        """Every planned picture submitted at once as a task on the task runner (DESIGN
        §12); `capture` takes its picture when the rover gets there. A picture taken at
        another time than planned is rendered here instead."""
        import os

        from pvt_app.rover.execute import planned_stops
        from pvt_app.tasks.runner import SCHEDULER_ENV, RunnerOptions, SharedCluster
        from pvt_rover_sim.render import render_task

        self.tasks = SharedCluster(RunnerOptions(os.environ.get(SCHEDULER_ENV), self.workers, quiet=True))
        truth = self.tasks.share(self.truth)
        for stop in planned_stops(self.mission):
            for view in stop.views:
                t = view.not_before_s
                future = self.tasks.submit(render_task, truth, self.shading, self.mission.camera,
                                           np.array(view.camera_center), look_at(view.camera_center, view.target),
                                           self._sun(t), self._noise_seed(view))
                self.prefetched.setdefault((view.stop, view.face), []).append((t, future))

    @property
    def renderer(self) -> Renderer:
        """The renderer of this process, built on first use."""
        if self._renderer is None:
            self._renderer = Renderer(self.truth, self.shading)
        return self._renderer

    def _write_truth(self, run_dir: Path) -> None:
        from pvt_app.files.atomic import write_bytes_atomic

        run_dir.mkdir(parents=True, exist_ok=True)
        source = Path(self.truth.source)
        if source.suffix.lower() == ".ply" and source.exists():
            shutil.copyfile(source, run_dir / "truth.ply.tmp")
            (run_dir / "truth.ply.tmp").replace(run_dir / "truth.ply")
        else:
            write_bytes_atomic(run_dir / "truth.ply", ply_bytes(self.truth.mesh))

    def describe(self) -> dict[str, Any]:
        spec = self.truth.spec
        return {
            "truth": "truth.ply", "truth_source": self.truth.source,
            "truth_spec": None if spec is None else spec.__dict__,
            "truth_triangles": self.truth.n_triangles, "truth_stats": self.truth.stats,
            "sun_at": "exact capture time (the site's sun model)",
            "pose_noise": self.mission.world.site.rover.pose_noise.model_dump(mode="json"),
            "render": {"workers": self.workers, "on": "task runner" if self.workers > 1 else "this process",
                       **self.shading.__dict__},
        }

    # --- RoverDriver -------------------------------------------------------------------

    def drive(self, leg: Leg) -> Arrival:
        self.state = "driving"
        if self.fault_at == ("drive", leg.stop):
            self._fail(Fault("drive", leg.stop, f"drive from position {leg.from_position} to "
                             f"{leg.to_position} failed (injected)"))
        self.clock = max(self.clock, leg.depart_s) + leg.metres / self.v_eff
        self.position = leg.to_position
        self.state = "ready"
        return Arrival(leg.stop, leg.to_position, self.clock, leg.goal)

    def capture(self, view: View) -> Capture:
        self.state = "imaging"
        t = max(self.clock, view.not_before_s)
        self.clock = t + self.service_s
        if self.fault_at == ("image", view.stop) and view.stop not in self.lost_at:
            self.lost_at.add(view.stop)
            self._fail(Fault("image", view.stop, f"image of face {view.face} lost (injected)", view.face))
        capture = self._picture(view, t, self._prefetched(view, t))
        self.state = "ready"
        return capture

    def render_view(self, view: View) -> Capture:
        """Capability `render_view`: the picture at the view's own time, off the plan's
        clock and route (the experiment's random views); no fault injection."""
        return self._picture(view, view.not_before_s, None)  # never one rendered ahead for the plan

    def truth_mesh(self) -> Path:
        """Capability `truth_mesh`: the truth terrain, as written into the run folder."""
        return Path(self.mission.run_dir) / "truth.ply"

    def _picture(self, view: View, t: float, image: np.ndarray | None) -> Capture:
        """The picture of `view` at `t`: `image` if it was rendered ahead, else rendered here."""
        sun = self._sun(t)
        r = look_at(view.camera_center, view.target)
        if image is None:
            image = self.renderer.render(self.mission.camera, np.array(view.camera_center), r, sun,
                                         self._noise_seed(view)).image
        self.images += 1
        noise = self.mission.world.site.rover.pose_noise
        if noise.zero:
            return Capture(view.stop, view.position, view.face, t, vec3(view.camera_center), mat3(r), image, vec3(sun))
        center, rotation = recorded_pose(np.array(view.camera_center), r, noise.position_m, noise.heading_deg,
                                         self.mission.seed, view.stop)
        return Capture(view.stop, view.position, view.face, t, vec3(center), mat3(rotation), image, vec3(sun),
                       vec3(view.camera_center), mat3(r))

    def _noise_seed(self, view: View) -> int:
        return int(np.random.SeedSequence([self.mission.seed, view.stop, view.face]).generate_state(1)[0])

    def _prefetched(self, view: View, t: float) -> np.ndarray | None:
        """The picture rendered on the task runner for this view at this time, if any."""
        queue = self.prefetched.get((view.stop, view.face))
        if not queue or abs(queue[0][0] - t) > 1e-9:
            return None
        return np.asarray(queue.pop(0)[1].result())

    def status(self) -> DriverStatus:
        return DriverStatus(self.state, self.clock, self.position, self.images, self.last_fault)

    def close(self) -> None:
        if self.tasks is not None:
            self.tasks.close()
            self.tasks = None
        if self._renderer is not None:
            self._renderer.close()
        if self.state != "faulted":
            self.state = "closed"

    # -------------------------------------------------------------------------------------

    def _fail(self, fault: Fault) -> None:
        self.last_fault = fault
        self.state = "faulted" if fault.kind == "drive" else "ready"
        raise RoverFault(fault)

    def _sun(self, t_s: float) -> np.ndarray:
        loaded = self.mission.world.loaded
        s = np.asarray(loaded.sun_plugin.directions(loaded.sun_config, loaded.site, np.array([t_s])), float)[0]
        return s / np.linalg.norm(s)
