"""Write a copy of a site with its `thresholds` (and camera resolution target) filled from a
`ThresholdReport`. Comments and key order of the site file survive (ruamel round trip);
the copy is checked by loading it before it replaces anything."""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Any

from pvt_app.errors import InputError
from pvt_app.thresholds.calculator import ThresholdReport


def filled_thresholds(current: Any, rep: ThresholdReport) -> tuple[dict[str, Any], list[str]]:
    """The site's thresholds (a validated Vector/ComponentThresholds) with the calculator's
    numbers put in; returns the new mapping and a line per change."""
    data = current.model_dump(mode="json")
    changes: list[str] = []

    def put(key: str, value: Any) -> None:
        if data.get(key) != value:
            changes.append(f"thresholds.{key}: {data.get(key)!r} → {value!r}")
        data[key] = value

    view_ceiling = round(rep.ceilings.relative_view_max_deg, 1)
    illum_ceiling = round(rep.ceilings.relative_illumination_max_deg, 1)
    put("relative_view_deg", [rep.min_relative_view_deg, max(view_ceiling, rep.min_relative_view_deg)])
    il = rep.illumination
    if data["angle_mode"] == "vector":
        put("relative_illumination_max_deg", illum_ceiling)
        if rep.view_max_deg is not None:
            put("view_max_deg", round(rep.view_max_deg, 1))
        if il is not None:
            put("illumination_deg", [round(il.min_deg, 1), round(il.max_deg, 1)])
    else:
        # Component form: per-component ceilings; the absolute component maxima need a
        # component-wise analysis the thesis does not give, so they are left as they are.
        put("relative_view_max_deg", [view_ceiling, view_ceiling])
        put("relative_illumination_max_deg", [illum_ceiling, illum_ceiling])
        if il is not None:
            put("illumination_min_deg", round(il.min_deg, 1))
    return data, changes


def write_filled_site(site_path: Path, site: Any, rep: ThresholdReport, out: Path) -> list[str]:
    """Write `out`: the site at `site_path` with thresholds and camera target filled.

    Returns the list of changes. Raises InputError when the result would not load."""
    from ruamel.yaml import YAML

    from pvt_app.files.atomic import write_text_atomic

    if rep.view_max_deg == 0.0:
        raise InputError("--distance", None, f"expected a distance within {rep.max_distance_straight_m:.4g} m "
                         "(eq. 4.1 for this camera and resolution); no view angle would be allowed")
    yaml = YAML()
    yaml.preserve_quotes = True
    doc = yaml.load(site_path.read_text())
    thresholds, changes = filled_thresholds(site.thresholds, rep)
    doc["thresholds"] = thresholds
    changes += _fill_camera(doc, site, rep)
    changes += _keep_relative_paths(doc, site_path, out)
    buf = io.StringIO()
    yaml.dump(doc, buf)
    text = buf.getvalue()
    _check_loads(text, out)
    write_text_atomic(out, text)
    return changes


def _fill_camera(doc: Any, site: Any, rep: ThresholdReport) -> list[str]:
    cam = rep.inputs.camera
    block = doc.setdefault("camera", {})
    changes = []
    wanted: dict[str, Any] = {"target_resolution_m": rep.inputs.resolution_m, "p_ratio": rep.inputs.p_ratio}
    if cam.name != "site":
        # The distances assume this camera, so visibility must use it too.
        wanted |= {"fov_deg": [round(f, 3) for f in cam.fov_deg], "pixels": list(cam.pixels)}
    for key, value in wanted.items():
        old = getattr(site.camera, key)
        old = list(old) if isinstance(old, tuple) else old
        if old != value:
            changes.append(f"camera.{key}: {old!r} → {value!r}")
        block[key] = value
    return changes


def _keep_relative_paths(doc: Any, site_path: Path, out: Path) -> list[str]:
    """A mesh path relative to the source site's folder is rewritten for the copy: relative
    when the file is inside the copy's folder, else absolute."""
    model = doc.get("coarse_model") or {}
    path = model.get("path") if hasattr(model, "get") else None
    if not isinstance(path, str) or Path(path).is_absolute():
        return []
    target = (site_path.parent / path).resolve()
    new = os.path.relpath(target, out.resolve().parent)
    if new == path:
        return []
    if new.startswith(".."):  # outside the copy's folder: an absolute path reads better
        new = str(target)
    model["path"] = new
    return [f"coarse_model.path: {path!r} → {new!r} (the same file, seen from the copy)"]


def _check_loads(text: str, out: Path) -> None:
    """Validate the new text as a site at `out`'s place, without touching `out`."""
    import tempfile

    from pvt_app.site import load_site

    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{out.stem}.", suffix=".yaml", dir=out.parent)
    try:
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
        try:
            load_site(tmp)
        except InputError as exc:
            raise InputError(out, exc.key, f"the filled site would not load: {exc.expected}") from None
    finally:
        Path(tmp).unlink(missing_ok=True)
