"""The time span the loaded kernels cover for one body: the ephemerides of the Sun and the body
(SPK) and, where its body-fixed frame rests on binary orientation data (Earth's EOP, the Moon's
PA), that data (binary PCK). Text PCKs (IAU_MARS) have no time limit. Call with the kernel lock
held, after `ensure_loaded`."""

from __future__ import annotations

from dataclasses import dataclass

_PCK_CLASS, _TK_CLASS = 2, 4
_MAX_FRAME_HOPS = 12


@dataclass(frozen=True)
class Coverage:
    """ET intervals [N, 2] (seconds past J2000 TDB) inside which everything needed is covered."""

    intervals: tuple[tuple[float, float], ...]

    def contains(self, et_lo: float, et_hi: float) -> bool:
        return any(a <= et_lo and et_hi <= b for a, b in self.intervals)

    def describe(self) -> str:
        import spiceypy

        if not self.intervals:
            return "nothing (the kernels cover no common time)"
        spans = [f"{_utc(spiceypy, a)} to {_utc(spiceypy, b)}" for a, b in self.intervals]
        return " and ".join(spans)


def _utc(spiceypy, et: float) -> str:  # type: ignore[no-untyped-def]
    return spiceypy.et2utc(et, "ISOC", 0) + "Z"


def loaded_files(kind: str) -> list[str]:
    import spiceypy

    return [spiceypy.kdata(i, kind)[0] for i in range(spiceypy.ktotal(kind))]


def body_coverage(body_id: int, frame: str) -> Coverage:
    """Where the Sun and `body_id` ephemerides and the orientation of `frame` are all covered."""
    import spiceypy

    window = None
    for naif_id in _spk_ids(body_id):
        window = _intersect(window, _spk_window(naif_id))
    for class_id in _binary_pck_ids(frame):
        window = _intersect(window, _pck_window(class_id))
    if window is None:
        return Coverage(((-1e300, 1e300),))
    n = spiceypy.wncard(window)
    return Coverage(tuple(tuple(spiceypy.wnfetd(window, i)) for i in range(n)))  # type: ignore[misc]


def _spk_ids(body_id: int) -> list[int]:
    """The Sun, the body and its system barycentre, where a loaded SPK has segments for them."""
    import spiceypy

    present: set[int] = set()
    for path in loaded_files("SPK"):
        present |= set(spiceypy.spkobj(path))
    wanted = [10, body_id] + ([body_id // 100] if body_id >= 100 else [])
    missing = [i for i in (10, body_id) if i not in present]
    if missing:
        names = ", ".join(spiceypy.bodc2n(i) for i in missing)
        raise LookupError(f"no loaded ephemeris (SPK) has {names}")
    return [i for i in wanted if i in present]


def _spk_window(naif_id: int):  # type: ignore[no-untyped-def]
    import spiceypy

    cover = spiceypy.cell_double(20000)
    for path in loaded_files("SPK"):
        if naif_id in spiceypy.spkobj(path):
            spiceypy.spkcov(path, naif_id, cover)
    return cover


def _pck_window(class_id: int):  # type: ignore[no-untyped-def]
    import spiceypy

    cover = spiceypy.cell_double(20000)
    for path in _binary_pcks():
        if class_id in _pck_ids(path):
            spiceypy.pckcov(path, class_id, cover)
    return cover


def _binary_pcks() -> list[str]:
    import spiceypy

    out = []
    for path in loaded_files("PCK"):
        if spiceypy.getfat(path) == ("DAF", "PCK"):
            out.append(path)
    return out


def _pck_ids(path: str) -> set[int]:
    import spiceypy

    ids = spiceypy.cell_int(1000)
    spiceypy.pckfrm(path, ids)
    return {int(i) for i in ids}


def _binary_pck_ids(frame: str) -> list[int]:
    """Binary-PCK class ids under `frame`'s chain of fixed offsets (TK) and PCK frames."""
    import spiceypy

    binary_ids: set[int] = set()
    for path in _binary_pcks():
        binary_ids |= _pck_ids(path)
    out: list[int] = []
    frame_id = spiceypy.namfrm(frame)
    for _ in range(_MAX_FRAME_HOPS):
        if frame_id == 0:
            break
        _centre, frame_class, class_id = spiceypy.frinfo(frame_id)
        if frame_class == _PCK_CLASS:
            if class_id in binary_ids:
                out.append(class_id)
            break
        if frame_class != _TK_CLASS:
            break
        frame_id = _tk_relative(frame_id)
    return out


def _tk_relative(frame_id: int) -> int:
    """The frame a TK (fixed-offset) frame is defined against, or 0 if the pool does not say."""
    import spiceypy

    name = spiceypy.frmnam(frame_id)
    for key in (f"TKFRAME_{frame_id}_RELATIVE", f"TKFRAME_{name}_RELATIVE"):
        with spiceypy.no_found_check():
            values, found = spiceypy.gcpool(key, 0, 1)
        if found:
            return spiceypy.namfrm(values[0])
    return 0


def _intersect(window, other):  # type: ignore[no-untyped-def]
    import spiceypy

    if window is None:
        return other
    return spiceypy.wnintd(window, other)
