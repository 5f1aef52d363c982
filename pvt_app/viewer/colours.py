"""Face colourings for the 3D view: lit faces, valid views, value earned (no meshcat here)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pvt_app.optwind.instance import Instance
from pvt_app.world.build import World

MODES = ("lit", "views", "value")
LIT_RGB = (1.0, 0.82, 0.30)
UNLIT_RGB = (0.16, 0.19, 0.32)
NONE_RGB = (0.35, 0.35, 0.35)
# viridis at five stops: perceptually even and readable by colour-blind users
_RAMP = np.array([
    [0.267, 0.005, 0.329], [0.229, 0.322, 0.546], [0.128, 0.567, 0.551],
    [0.369, 0.789, 0.383], [0.993, 0.906, 0.144],
])


@dataclass(frozen=True)
class FaceColouring:
    """What the faces show. `values` [P]: the number behind each colour (1/0 lit, count of
    valid views, value earned); `rgb` [P, 3] in 0..1; `legend` says how to read it."""

    mode: str
    division: int
    values: np.ndarray
    rgb: np.ndarray
    legend: str


def ramp(fraction: np.ndarray) -> np.ndarray:
    """Colours [N, 3] for fractions in 0..1 (viridis); exactly 0 is grey ('none')."""
    f = np.clip(np.asarray(fraction, float), 0.0, 1.0)
    x = f * (len(_RAMP) - 1)
    lo = np.minimum(np.floor(x).astype(int), len(_RAMP) - 2)
    w = (x - lo)[:, None]
    rgb = _RAMP[lo] * (1 - w) + _RAMP[lo + 1] * w
    rgb[f <= 0.0] = NONE_RGB
    return rgb


def valid_view_counts(inst: Instance, division: int) -> np.ndarray:
    """[P]: positions from which each face has a valid view in `division` (absolute
    thresholds: visible, not too oblique, lit within the illumination interval)."""
    from pvt_app.optwind.value import absolute_ratings

    ratings = absolute_ratings(inst)
    return (ratings.view_ok & ratings.sun_ok[division][None, :]).sum(axis=0)


def face_colouring(
    world: World, mode: str, division: int, *, instance: Instance | None = None,
    face_values: np.ndarray | None = None,
) -> FaceColouring:
    """Colour the coarse model's faces by `mode` ('lit', 'views' or 'value') in `division`."""
    n_faces = len(world.faces)
    if not 0 <= division < world.n_divisions:
        raise ValueError(f"division {division} out of range 0..{world.n_divisions - 1}")
    if mode == "lit":
        lit = world.lit[division].astype(bool)
        rgb = np.where(lit[:, None], LIT_RGB, UNLIT_RGB)
        return FaceColouring(mode, division, lit.astype(float), rgb,
                             f"division {division}: yellow = lit, dark blue = in shadow")
    if mode == "views":
        if instance is None:
            raise ValueError("mode 'views' needs the instance (its ratings give the valid views)")
        counts = valid_view_counts(instance, division).astype(float)
        top = max(float(counts.max(initial=0.0)), 1.0)
        return FaceColouring(mode, division, counts, ramp(counts / top),
                             f"division {division}: valid views per face, grey = none, yellow = {top:g}")
    if mode == "value":
        if face_values is None:
            raise ValueError("mode 'value' needs face_values (e.g. PlanScore.face_scores)")
        values = np.asarray(face_values, float)
        if values.shape != (n_faces,):
            raise ValueError(f"face_values: expected shape ({n_faces},), got {values.shape}")
        cap = instance.cap if instance is not None else np.full(n_faces, max(float(values.max(initial=0)), 1e-12))
        return FaceColouring(mode, division, values, ramp(values / np.maximum(cap, 1e-12)),
                             "value earned per face: grey = none, yellow = the face's cap")
    raise ValueError(f"mode {mode!r}: expected one of {', '.join(MODES)}")
