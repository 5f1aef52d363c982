"""A third party adds a planner by installing a package with a `pvt_app` entry point."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

PLANNER = '''
from pvt_app.hookspecs import hookimpl
from pvt_app.optwind.contract import Option
from pvt_app.optwind.plan import Plan, Stop
from pvt_app.optwind.sequence import node_faces


class FirstNode:
    """Stops at the first node that validly sees anything, and images it all."""

    name = "first-node"
    description = "a tiny planner from a third-party package"
    options = (Option("skip", int, 0, "nodes with views to skip first", minimum=0),)

    def plan(self, instance, request):
        useful = [i for i, faces in enumerate(node_faces(instance)) if len(faces)]
        node = useful[request.options["skip"]]
        return Plan((Stop(node, tuple(int(f) for f in node_faces(instance)[node])),))


@hookimpl
def pvt_register_planners(register):
    register(FirstNode())
'''

PYPROJECT = '''
[build-system]
requires = ["setuptools"]
build-backend = "setuptools.build_meta"

[project]
name = "pvt-first-node"
version = "0.1"

[project.entry-points.pvt_app]
first_node = "pvt_first_node"
'''


def test_installed_planner_runs_through_pvt_plan(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "pvt_first_node").mkdir(parents=True)
    (pkg / "pvt_first_node" / "__init__.py").write_text(textwrap.dedent(PLANNER))
    (pkg / "pyproject.toml").write_text(PYPROJECT)
    target = tmp_path / "site-packages"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
         "--target", str(target), str(pkg)],
        check=True, capture_output=True,
    )
    env = {**os.environ, "PYTHONPATH": str(target)}
    listed = subprocess.run([sys.executable, "-m", "pvt_app.cli", "planners"], env=env,
                            capture_output=True, text=True, check=True)
    assert "first-node" in listed.stdout and "a tiny planner from a third-party package" in listed.stdout
    out = subprocess.run(
        [sys.executable, "-m", "pvt_app.cli", "plan", "simple-pit", "--planner", "first-node:skip=1", "--json"],
        env=env, capture_output=True, text=True, check=True,
    )
    data = json.loads(out.stdout)
    assert data["planner"] == "first-node:skip=1"
    assert data["score"]["feasible"] and data["score"]["value_pct"] > 0
    assert len(data["plan"]["stops"]) == 1
