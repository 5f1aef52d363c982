"""The planning world W = (T, L, P) (thesis §3.2, §6.2): illumination, positions,
visibility and path distances, built from a site."""

from pvt_app.world.build import World, build_world
from pvt_app.world.project import Project, open_world

__all__ = ["Project", "World", "build_world", "open_world"]
