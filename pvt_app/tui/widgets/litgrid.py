"""The faces × divisions lit table as a coloured grid."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from rich.text import Text
from textual.widgets import Static

from pvt_app.optwind.instance import Instance
from pvt_app.optwind.value import absolute_ratings
from pvt_app.report.timeline import sun_az_el

if TYPE_CHECKING:
    from pvt_app.world.build import World

LEGEND = (("██", "green", "lit, illumination within the thresholds"),
          ("▒▒", "yellow", "lit, illumination out of range"), ("··", "grey42", "unlit"))


def lit_grid_text(world: World, inst: Instance) -> Text:
    """Rows are divisions (mid time, sun azimuth and elevation), columns are faces."""
    _, el = sun_az_el(world.sun)
    ok = absolute_ratings(inst).sun_ok
    n_faces = len(world.faces)
    out = Text()
    out.append("div  mid h    sun el  ", style="bold")
    for p in range(n_faces):
        out.append(f"{p:<2}" if p % 5 == 0 else "  ", style="bold")
    out.append("\n")
    for t in range(world.n_divisions):
        mid = (t + 0.5) * world.division_s / 3600.0
        out.append(f"{t:<4} {mid:7.1f}  {el[t]:6.1f}°  ")
        for p in range(n_faces):
            glyph, style, _ = LEGEND[0 if ok[t, p] else 1 if world.lit[t, p] else 2]
            out.append(glyph, style=style)
        out.append(f"  {int(world.lit[t].sum())}/{n_faces} lit\n")
    never = np.flatnonzero(~world.lit.any(axis=0))
    out.append("\n")
    for glyph, style, meaning in LEGEND:
        out.append(glyph, style=style)
        out.append(f" {meaning}   ")
    out.append(f"\nnever lit: {', '.join(map(str, never)) if len(never) else 'none'}")
    return out


class LitGrid(Static):
    def show(self, world: World | None, inst: Instance | None) -> None:
        self.update("No world yet." if world is None or inst is None else lit_grid_text(world, inst))
