"""The Chapter 4 calculator: every threshold the thesis derives, from one set of inputs.

Pure numbers (no site, no files): `calculate` returns a `ThresholdReport`; `sitefill.py`
turns a report into a site's `thresholds`, `textout` lines are in `report_text`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from pvt_app.thresholds import ambiguity
from pvt_app.thresholds.cameras import CameraSpec
from pvt_app.thresholds.coverage import TABLE_4_1, Ceilings, MatchDecay, relative_ceilings
from pvt_app.thresholds.detectability import DetectabilityFit, IlluminationInterval, illumination_interval
from pvt_app.thresholds.resolution import max_distance_m, max_distance_straight_m, max_view_angle_deg

#: View angle used to crop the detectability surface when no distance sets one (Table 7.1).
DEFAULT_VIEW_MAX_DEG = 43.0
#: Target percentage of the peak detection rate (Fig. 4.16).
DEFAULT_DETECT_PCT = 60.0
#: Target match percentage behind Table 7.1's 15°/15° ceilings (§4.4.3).
DEFAULT_MATCH_PCT = 5.0
DEFAULT_LOCALISATION_PX = 0.2
TABLE_ANGLES_DEG = (0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0)


@dataclass(frozen=True)
class CalculatorInputs:
    """What the user chose: resolution (m), p_ratio, match and detection targets (%),
    localisation precision (px), rock type for Table 4.1, an optional expected viewing
    distance (m) and relative view ceiling (deg), an optional detectability surface."""

    camera: CameraSpec
    resolution_m: float
    p_ratio: float = 3.0
    match_pct: float = DEFAULT_MATCH_PCT
    localisation_px: float = DEFAULT_LOCALISATION_PX
    rock: str = "all"
    decay: MatchDecay | None = None  # measured k values instead of a Table 4.1 row
    distance_m: float | None = None
    relative_view_max_deg: float | None = None
    view_max_deg: float | None = None
    detectability: DetectabilityFit | None = None
    detect_pct: float = DEFAULT_DETECT_PCT
    detectability_source: str = ""


@dataclass(frozen=True)
class ThresholdReport:
    """Every number of the calculator, in metres and degrees."""

    inputs: CalculatorInputs
    max_distance_straight_m: float
    max_distance_by_view_m: dict[float, float]
    view_max_deg: float | None
    view_max_source: str
    min_relative_view_raw_deg: float
    min_relative_view_deg: float
    min_relative_view_simple_deg: float
    min_relative_vector_deg: float
    decay: MatchDecay
    ceilings: Ceilings
    illumination: IlluminationInterval | None
    warnings: tuple[str, ...]

    def to_json(self) -> dict[str, object]:
        cam = self.inputs.camera
        return {
            "camera": {"name": cam.name, "pixels": list(cam.pixels), "fov_deg": list(cam.fov_deg),
                       "focal_mm": cam.focal_mm, "pitch_um": cam.pitch_um},
            "resolution_m": self.inputs.resolution_m, "p_ratio": self.inputs.p_ratio,
            "max_distance_straight_m": self.max_distance_straight_m,
            "max_distance_by_view_m": {f"{k:g}": v for k, v in self.max_distance_by_view_m.items()},
            "distance_m": self.inputs.distance_m,
            "view_max_deg": self.view_max_deg, "view_max_source": self.view_max_source,
            "localisation_px": self.inputs.localisation_px,
            "min_relative_view_deg": self.min_relative_view_deg,
            "min_relative_view_raw_deg": self.min_relative_view_raw_deg,
            "min_relative_view_simple_deg": self.min_relative_view_simple_deg,
            "min_relative_vector_deg": self.min_relative_vector_deg,
            "match_pct": self.inputs.match_pct, "rock": None if self.inputs.decay else self.inputs.rock,
            "k_view": self.decay.k_view, "k_illum": self.decay.k_illum,
            "ceilings": asdict(self.ceilings),
            "illumination": None if self.illumination is None else asdict(self.illumination),
            "detectability_source": self.inputs.detectability_source or None,
            "warnings": list(self.warnings),
        }


def calculate(inputs: CalculatorInputs) -> ThresholdReport:
    """All of Chapter 4's thresholds for `inputs` (ValueError on out-of-range numbers)."""
    cam, r, p = inputs.camera, inputs.resolution_m, inputs.p_ratio
    straight = max_distance_straight_m(cam, r, p)
    by_view = {a: float(max_distance_m(cam, r, a, p)) for a in TABLE_ANGLES_DEG}
    view_max, source = _view_max(inputs)
    raw = ambiguity.min_relative_view_deg(inputs.localisation_px, cam)
    threshold = ambiguity.just_above(raw)
    simple = ambiguity.min_relative_view_simple_deg(inputs.localisation_px)
    vector = ambiguity.min_relative_vector_deg(inputs.localisation_px, cam)
    decay = inputs.decay or TABLE_4_1[inputs.rock]
    ceilings = relative_ceilings(decay, inputs.match_pct, inputs.relative_view_max_deg)
    illum = None
    if inputs.detectability is not None:
        illum = illumination_interval(inputs.detectability, view_max if view_max is not None else DEFAULT_VIEW_MAX_DEG,
                                      inputs.detect_pct)
    warnings = _warnings(inputs, threshold, ceilings, illum, view_max)
    return ThresholdReport(inputs, straight, by_view, view_max, source, raw, threshold, simple, vector, decay,
                           ceilings, illum, warnings)


def _view_max(inputs: CalculatorInputs) -> tuple[float | None, str]:
    if inputs.distance_m is not None:
        angle = max_view_angle_deg(inputs.camera, inputs.resolution_m, inputs.distance_m, inputs.p_ratio)
        return angle, f"eq. 4.2 at {inputs.distance_m:g} m"
    if inputs.view_max_deg is not None:
        return inputs.view_max_deg, "given"
    return None, "not set (give --distance)"


def _warnings(inputs: CalculatorInputs, min_rel: float, ceilings: Ceilings,
              illum: IlluminationInterval | None, view_max: float | None) -> tuple[str, ...]:
    out = []
    if ceilings.relative_view_max_deg < min_rel:
        out.append(f"the relative view ceiling {ceilings.relative_view_max_deg:.1f}° is below the minimum "
                   f"{min_rel:g}°: no pair can meet both; lower --match-pct or --localisation-px")
    if view_max == 0.0:
        out.append(f"even straight on, {inputs.distance_m:g} m is beyond eq. 4.1's distance for this resolution")
    if inputs.detectability is None:
        out.append("no detectability surface (--detectability none): the illumination interval is not computed")
    elif illum is None:
        out.append(f"the detectability surface never reaches {inputs.detect_pct:g} % of its peak")
    return tuple(out)


def report_text(rep: ThresholdReport) -> str:
    """The report as a short human-readable table."""
    i, cam = rep.inputs, rep.inputs.camera
    lines = [
        f"camera {cam.name}: {cam.pixels[0]}×{cam.pixels[1]} px, fov {cam.fov_deg[0]:.2f}°×{cam.fov_deg[1]:.2f}°",
        f"3D resolution {i.resolution_m:g} m at p_ratio {i.p_ratio:g}",
        f"  max viewing distance straight on (eq. 4.1): {rep.max_distance_straight_m:.4g} m",
        "  by view angle (eq. 4.2): " + ", ".join(f"{a:g}° {d:.4g} m" for a, d in rep.max_distance_by_view_m.items()),
        "  max view angle: " + (f"{rep.view_max_deg:.1f}° ({rep.view_max_source})" if rep.view_max_deg is not None
                                else rep.view_max_source),
        f"minimum relative view angle at {i.localisation_px:g} px (§4.4.4 two-camera simulation): "
        f"{rep.min_relative_view_deg:g}° (too-small region reaches {rep.min_relative_view_raw_deg:.2f}°; "
        f"simple δ/sin β model {rep.min_relative_view_simple_deg:.2f}°)",
        f"relative-angle ceilings for {i.match_pct:g} % matched (eq. 4.4, "
        f"{'given k' if i.decay else 'Table 4.1 ' + i.rock}: "
        f"k_view {rep.decay.k_view:g}, k_illum {rep.decay.k_illum:g}): view ≤ "
        f"{rep.ceilings.relative_view_max_deg:.1f}°, illumination ≤ {rep.ceilings.relative_illumination_max_deg:.1f}°",
        f"  (the line runs from view {rep.ceilings.view_intercept_deg:.1f}° at 0° illumination to illumination "
        f"{rep.ceilings.illum_intercept_deg:.1f}° at 0° view)",
    ]
    if rep.illumination is not None:
        il = rep.illumination
        lines.append(f"illumination interval for ≥ {il.target_pct:g} % of peak detections at view ≤ "
                     f"{il.view_max_deg:.1f}° (§4.4.2): [{il.min_deg:.1f}°, {il.max_deg:.1f}°] "
                     f"(peak at {il.peak_illum_deg:.1f}°; surface: {i.detectability_source or 'given'})")
    lines += [f"warning: {w}" for w in rep.warnings]
    return "\n".join(lines)
