"""The sun's elevation and azimuth over the mission (textual-plotext)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from textual_plotext import PlotextPlot

from pvt_app.report.timeline import sun_az_el

if TYPE_CHECKING:
    from pvt_app.world.build import World

SAMPLES = 240


def sun_track(world: World, samples: int = SAMPLES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mission hours [N], sun azimuth and elevation [N] degrees, from the site's sun model."""
    loaded, site = world.loaded, world.site
    times = np.linspace(0.0, site.mission.duration, samples)
    az, el = sun_az_el(np.asarray(loaded.sun_plugin.directions(loaded.sun_config, site, times), float))
    return times / 3600.0, az, el


class SunPlot(PlotextPlot):
    def show(self, world: World | None) -> None:
        plt = self.plt
        plt.clear_data()
        plt.clear_figure()
        if world is None:
            plt.title("no world yet")
            self.refresh()
            return
        hours, az, el = sun_track(world)
        plt.plot(hours.tolist(), el.tolist(), label="elevation (°, left)", color="orange")
        plt.plot(hours.tolist(), az.tolist(), label="azimuth (°, right)", color="cyan", yside="right")
        for t in range(1, world.n_divisions):
            plt.vline(t * world.division_s / 3600.0, color="gray")
        plt.title(f"sun over the mission — {world.n_divisions} divisions of {world.division_s / 3600:.1f} h")
        plt.xlabel("mission time (h)")
        self.refresh()
