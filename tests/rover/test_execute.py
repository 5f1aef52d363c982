"""Small pieces of the executor: UTC stamps, pixel sizes, option checking."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from pvt_app.errors import InputError
from pvt_app.optwind.contract import Option
from pvt_app.rover.execute import checked_options, parse_pixels, utc_at


def site(start: str | None) -> SimpleNamespace:
    return SimpleNamespace(mission=SimpleNamespace(start=start))


def test_utc_is_the_mission_start_plus_mission_time() -> None:
    assert utc_at(site("2026-03-20T10:00:00Z"), 3725.5) == "2026-03-20T11:02:05.500Z"
    assert utc_at(site("2026-03-20T10:00:00"), 0.0) == "2026-03-20T10:00:00.000Z"  # naive means UTC
    assert utc_at(site(None), 10.0) is None


def test_pixels() -> None:
    assert parse_pixels("640x480") == (640, 480) and parse_pixels(None) is None
    for bad in ("640", "640x", "4x4", "axb"):
        with pytest.raises(InputError, match="--pixels"):
            parse_pixels(bad)


def test_driver_options_are_typed_and_bounded() -> None:
    plugin = SimpleNamespace(name="d", options=(Option("n", int, 2, "", minimum=1), Option("mode", str, "a", "", choices=("a", "b"))))
    assert checked_options(plugin, {"n": "3"}) == {"n": 3, "mode": "a"}
    with pytest.raises(InputError, match="expected ≥ 1"):
        checked_options(plugin, {"n": 0})
    with pytest.raises(InputError, match="expected one of a, b"):
        checked_options(plugin, {"mode": "c"})
    with pytest.raises(InputError, match="unknown option of driver 'd'; it takes n, mode"):
        checked_options(plugin, {"speed": 1})
