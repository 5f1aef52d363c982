"""Coarse models from geographic data: a latitude/longitude outline (`geo-outline`) and a
digital elevation model trimmed around the feature (`dem`), thesis §6.1–6.2 and §7.1."""

from __future__ import annotations

from pvt_app.hookspecs import CommandRegister, Register, hookimpl
from pvt_app.site.contract import CoarseModelPlugin
from pvt_coarse_geo.dem import DemModel
from pvt_coarse_geo.outline import GeoOutlineModel


@hookimpl
def pvt_register_coarse_models(register: Register[CoarseModelPlugin]) -> None:
    register(GeoOutlineModel())
    register(DemModel())


@hookimpl
def pvt_register_commands(commands: CommandRegister) -> None:
    from pvt_coarse_geo.site_new import add_site_new_arguments, cmd_site_new

    sp = commands.add("new", cmd_site_new, "write a commented site file for a lat/lon outline or a DEM", group="site",
                      description="write a commented, valid site file for a feature given by a lat/lon outline "
                                  "(KML or GeoJSON) or a DEM; `pvt world FILE` then builds it")
    add_site_new_arguments(sp)
