"""The Chapter 4 toolkit imports no renderer, SIFT or mesh library at module level."""

from __future__ import annotations

import subprocess
import sys


def test_toolkit_modules_import_nothing_heavy():
    code = (
        "import sys\n"
        "import pvt_app.thresholds.calculator, pvt_app.thresholds.sitefill, pvt_app.commands.thresholds\n"
        "import pvt_rover_sim.lab, pvt_rover_sim.lab_cli\n"
        "lab = {'pvt_rover_sim', 'pvt_rover_sim.lab', 'pvt_rover_sim.lab_cli'}\n"
        "bad = [m for m in sys.modules if m.split('.')[0] in "
        "('pvt_rover_sim', 'pycolmap', 'trimesh', 'embreex', 'textual', 'meshcat', 'PIL') and m not in lab]\n"
        "print(bad); raise SystemExit(1 if bad else 0)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
