"""Built-in coarse models: a cylinder, an extruded outline, and a mesh file."""

from __future__ import annotations

from pvt_app.hookspecs import Register, hookimpl
from pvt_app.site.contract import CoarseModelPlugin
from pvt_coarse_basic.prism import CylinderModel, OutlineModel


@hookimpl
def pvt_register_coarse_models(register: Register[CoarseModelPlugin]) -> None:
    register(CylinderModel())
    register(OutlineModel())
    try:
        from pvt_coarse_basic.meshfile import MeshFileModel
    except ImportError:  # the mesh model lands separately; the others work without it
        return
    register(MeshFileModel())
