"""The 3D scene (meshcat in a browser): faces coloured by light, views or value; the rover
positions, the plan's path and one step of the rover's day.

This package is the only place that imports meshcat, and only inside the functions that
draw, so `import pvt_app.viewer` works where meshcat is not installed.
"""

from pvt_app.viewer.colours import MODES, FaceColouring, face_colouring
from pvt_app.viewer.scene import SceneViewer, ViewerError

__all__ = ["MODES", "FaceColouring", "SceneViewer", "ViewerError", "face_colouring"]
