"""Executing a plan with a rover driver and writing the run directory.

The executor derives legs and views from `score_plan` (the one schedule), hands them to the
driver one at a time, and logs everything as it happens. A drive fault ends the run at that
stop; an image fault loses that picture and the run goes on.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pvt_app.errors import InputError
from pvt_app.rover.camera import PinholeCamera
from pvt_app.rover.contract import RoverDriver, RoverDriverPlugin, TruthSource
from pvt_app.rover.runlog import RunLogWriter
from pvt_app.rover.types import Leg, RoverFault, RoverMission, View, vec3

if TYPE_CHECKING:
    from pvt_app.optwind.plan import Plan
    from pvt_app.world.project import Project


@dataclass(frozen=True)
class PlannedStop:
    """A leg and the views taken at its end."""

    leg: Leg
    views: tuple[View, ...]


@dataclass(frozen=True)
class RunOutcome:
    status: str  # 'complete' or 'fault'
    images: int
    planned_images: int
    faults: tuple[dict[str, Any], ...]
    run_dir: Path


def planned_stops(mission: RoverMission) -> list[PlannedStop]:
    """Legs and views of the plan, with the times `score_plan` gives them."""
    world, inst, score = mission.world, mission.instance, mission.score
    here, depart = int(inst.spec.positions.start), 0.0
    out = []
    for k, s in enumerate(score.stops):
        to = int(s.position)
        if not np.isfinite(s.leg_m):
            raise InputError(None, f"plan stops[{k}]",
                             f"position {to} is unreachable from position {here}")
        leg = Leg(k, here, to, float(s.leg_m), depart, float(s.arrival_s), vec3(world.positions[to]))
        views = tuple(
            View(k, to, int(v.face), float(v.start_s), vec3(world.cameras[to]),
                 vec3(world.faces.center[v.face]), vec3(world.faces.normal[v.face]))
            for v in s.views
        )
        out.append(PlannedStop(leg, views))
        here, depart = to, float(s.depart_s)
    return out


def utc_at(site: Any, t_s: float) -> str | None:
    """ISO-8601 UTC of mission time `t_s` when the site has `mission.start`, else None."""
    start = site.mission.start
    if not start:
        return None
    t0 = dt.datetime.fromisoformat(start.replace("Z", "+00:00"))
    if t0.tzinfo is None:
        t0 = t0.replace(tzinfo=dt.UTC)
    when = t0.astimezone(dt.UTC) + dt.timedelta(seconds=t_s)
    return when.isoformat(timespec="milliseconds").replace("+00:00", "Z")


def execute(mission: RoverMission, driver: Any, writer: RunLogWriter,
            progress: Callable[[str], None] | None = None, driver_name: str = "driver") -> RunOutcome:
    """Drive every leg and take every view, logging as it goes (on a resumed run, the views
    already captured are skipped)."""
    from pvt_app.boundary import plugin_code

    site = mission.world.site
    stops = planned_stops(mission)
    planned = sum(len(s.views) for s in stops)
    status = "complete"
    try:
        with plugin_code("rover driver", driver_name):
            status = _run_stops(stops, driver, writer, site, progress)
    except KeyboardInterrupt:
        writer.finish("interrupted", planned_images=planned)
        raise
    except Exception as exc:
        writer.finish("error", planned_images=planned, error=f"{type(exc).__name__}: {exc}")
        raise
    writer.finish(status, planned_images=planned)
    return RunOutcome(status, writer.meta["images"], planned, tuple(writer.meta["faults"]), writer.dir)


def _run_stops(stops: list[PlannedStop], driver: Any, writer: RunLogWriter, site: Any,
               progress: Callable[[str], None] | None) -> str:
    status = "complete"
    done = writer.captured()  # (stop, face) → pictures already on disk (a resumed run)
    for ps in stops:
        todo = [v for v in ps.views if not _take(done, v)]
        try:
            arrival = driver.drive(ps.leg)  # every leg, so the driver is where the plan says
        except RoverFault as exc:
            writer.fault(exc.fault)
            status = "fault"
            break
        if ps.views and not todo:
            continue  # this stop was finished before the run was interrupted: logged already
        writer.event({"event": "drive", "stop": ps.leg.stop, "from": ps.leg.from_position,
                      "to": ps.leg.to_position, "metres": ps.leg.metres, "t_s": arrival.t_s})
        for view in todo:
            try:
                cap = driver.capture(view)
            except RoverFault as exc:
                writer.fault(exc.fault)
                status = "fault"
                continue
            name = writer.capture(cap, utc_at(site, cap.t_s))
            if progress:
                progress(f"stop {view.stop} face {view.face}: {name} at t = {cap.t_s:.0f} s")
    return status


def _take(done: dict[tuple[int, int], int], view: View) -> bool:
    """True (and one fewer left) if this view's picture was taken before a resume."""
    key = (view.stop, view.face)
    if done.get(key, 0) > 0:
        done[key] -= 1
        return True
    return False


def parse_pixels(text: str | None, source: str = "--pixels") -> tuple[int, int] | None:
    if text is None:
        return None
    try:
        w, h = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise InputError(None, source, f"expected WIDTHxHEIGHT such as 640x480, got {text!r}") from None
    if w < 8 or h < 8:
        raise InputError(None, source, f"expected at least 8x8 pixels, got {text!r}")
    return w, h


def site_camera(site: Any, pixels: tuple[int, int] | None = None) -> PinholeCamera:
    """The site's camera (fields of view, pixels), optionally at another pixel count."""
    return PinholeCamera.from_fov(tuple(site.camera.fov_deg), pixels or tuple(site.camera.pixels))


def simulate(project: Project, plan: Plan, out: str | Path, *, plan_path: str | Path | None = None,
             driver_name: str = "sim", seed: int = 0, pixels: tuple[int, int] | None = None,
             options: dict[str, Any] | None = None, overwrite: bool = False,
             progress: Callable[[str], None] | None = None, resume: bool = False) -> RunOutcome:
    """Open the driver `driver_name` of the project's host and execute `plan` (made for the
    project's instance; `plan_path` is where it was read from, for run.json) into `out` (or,
    with `resume`, go on with an interrupted run there from its last captured picture)."""
    from pvt_app.boundary import plugin_code
    from pvt_app.optwind.provenance import plan_digest
    from pvt_app.optwind.value import score_plan
    from pvt_app.plugins import ROVER_DRIVERS

    plugin = project.host.one(ROVER_DRIVERS, driver_name, None, "--driver")
    options = checked_options(plugin, options or {})
    inst = project.instance
    if plan.instance_hash is None:
        raise InputError(plan_path, "instance_hash", f"expected the hash of the instance the plan was made for ({inst.hash})")
    score = score_plan(inst, plan)
    camera = site_camera(project.site, pixels)
    meta = {"site": str(Path(project.loaded.path).resolve()),
            "plan": None if plan_path is None else str(Path(plan_path).resolve()),
            "instance_hash": inst.hash, "plan_sha256": plan_digest(plan, inst), "driver": driver_name, "seed": seed}
    writer = RunLogWriter(out, overwrite=overwrite, resume=meta if resume else None)
    mission = RoverMission(project.world, inst, plan, score, camera, seed, options, writer.dir)
    planned_stops(mission)  # refuses unreachable legs before anything is written
    with plugin_code("rover driver", driver_name):
        driver = plugin.open(mission)
        described = {**driver.describe(), **truth_record(driver, writer.dir)}
    try:
        writer.begin({**meta, **described}, camera)
        return execute(mission, driver, writer, progress, driver_name)
    finally:
        with plugin_code("rover driver", driver_name):
            driver.close()


def truth_record(driver: RoverDriver, run_dir: Path) -> dict[str, str]:
    """run.json's `truth` from a driver with the `truth_mesh` capability; nothing for a
    driver without it. A mesh outside the run is copied in as truth.ply: a run directory
    names only files inside itself (rover/runstate.py), so it cannot point elsewhere."""
    from pvt_app.files.atomic import write_bytes_atomic

    if not isinstance(driver, TruthSource):
        return {}
    mesh = Path(driver.truth_mesh()).resolve()
    root = Path(run_dir).resolve()
    if mesh.is_relative_to(root):
        return {"truth": str(mesh.relative_to(root))}
    write_bytes_atomic(root / "truth.ply", mesh.read_bytes())
    return {"truth": "truth.ply"}


def checked_options(plugin: RoverDriverPlugin, given: dict[str, Any]) -> dict[str, Any]:
    """The driver's options with defaults filled in; types and bounds checked."""
    known = {o.name: o for o in getattr(plugin, "options", ())}
    out = {name: o.default for name, o in known.items()}
    for name, value in given.items():
        option = known.get(name)
        if option is None:
            raise InputError(None, f"--option {name}", f"unknown option of driver {plugin.name!r}; it takes {', '.join(known) or 'none'}")
        out[name] = _option_value(option, value)
    return out


def _option_value(option: Any, value: Any) -> Any:
    where = f"--option {option.name}"
    try:
        if option.type is bool and isinstance(value, str):
            value = {"true": True, "false": False, "1": True, "0": False}[value.lower()]
        typed = option.type(value)
    except (ValueError, TypeError, KeyError):
        raise InputError(None, where, f"expected a {option.type.__name__}, got {value!r}") from None
    if option.minimum is not None and typed < option.minimum:
        raise InputError(None, where, f"expected ≥ {option.minimum}, got {typed}")
    if option.maximum is not None and typed > option.maximum:
        raise InputError(None, where, f"expected ≤ {option.maximum}, got {typed}")
    if option.choices and typed not in option.choices:
        raise InputError(None, where, f"expected one of {', '.join(option.choices)}, got {typed!r}")
    return typed


def sun_unit(v: Any) -> np.ndarray:
    a = np.asarray(v, float)
    return a / np.linalg.norm(a)
