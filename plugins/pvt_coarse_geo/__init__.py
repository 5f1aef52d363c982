"""Coarse models from geographic data: a latitude/longitude outline (`geo-outline`) and a
digital elevation model trimmed around the feature (`dem`), thesis §6.1–6.2 and §7.1."""

from __future__ import annotations

from pvt_app.hookspecs import hookimpl
from pvt_app.interfaces import CoarseModelPlugin, Register
from pvt_coarse_geo.dem import DemModel
from pvt_coarse_geo.outline import GeoOutlineModel


@hookimpl
def pvt_register_coarse_models(register: Register[CoarseModelPlugin]) -> None:
    register(GeoOutlineModel())
    register(DemModel())
