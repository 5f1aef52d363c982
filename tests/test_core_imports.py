"""The core stays importable without Textual and meshcat (STYLE: layout shows the architecture)."""

from __future__ import annotations

import subprocess
import sys

CORE = [
    "pvt_app.cli", "pvt_app.site", "pvt_app.world", "pvt_app.world.instance", "pvt_app.optwind.value",
    "pvt_app.optwind.plan", "pvt_app.plugins", "pvt_app.hookspecs", "pvt_coarse_basic",
    "pvt_sun_analytic", "pvt_planner_greedy", "pvt_sun_spice", "pvt_coarse_geo",
    "pvt_app.viewer",  # the viewer imports meshcat only inside the functions that draw
    "pvt_app.rover.execute", "pvt_app.rover.runlog", "pvt_rover_sim.driver",
    "pvt_app.thresholds.calculator", "pvt_app.recon.evaluate", "pvt_app.commands.recon",
    "pvt_app.report.timeline", "pvt_app.state.session", "pvt_app.state.settings", "pvt_app.site.edit", "pvt_app.planning.job",
]


def test_core_imports_with_textual_and_meshcat_blocked():
    code = (
        "import sys\n"
        "for name in ('textual', 'meshcat'):\n"
        "    sys.modules[name] = None  # any import of them now raises ImportError\n"
        f"for mod in {CORE!r}:\n"
        "    __import__(mod)\n"
        "from pvt_app.cli import main\n"
        "raise SystemExit(main(['world', 'simple-pit', '--json']) and 3)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert '"J_max"' in result.stdout


def test_optwind_does_not_import_geometry_or_world():
    code = (
        "import sys, pvt_app.optwind.value, pvt_app.optwind.plan, pvt_app.optwind.schedule\n"
        "bad = [m for m in sys.modules if m.startswith(('pvt_app.world', 'pvt_app.geometry', 'trimesh'))]\n"
        "print(bad); raise SystemExit(1 if bad else 0)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
