"""What the project requires is imported plainly by the tests, never skipped: a broken
install of a required package must fail, not turn into skips. Only packages outside the
core dependencies and the `test` extra may be `importorskip`-ed."""

from __future__ import annotations

import ast
import re
import tomllib
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def required_distributions() -> set[str]:
    """Core dependencies and the `test` extra (with the extras it names), normalised."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = project["optional-dependencies"]
    wanted = list(project["dependencies"]) + list(extras["test"])
    for spec in extras["test"]:
        if spec.startswith("pvt["):
            for extra in spec[4:spec.index("]")].split(","):
                wanted += extras[extra.strip()]
    return {_normal(re.split(r"[<>=!\[; ]", spec, maxsplit=1)[0]) for spec in wanted if not spec.startswith("pvt[")}


def _normal(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def skipped_imports() -> list[tuple[str, str]]:
    """(test file, module) for every `pytest.importorskip("module")` in the tests."""
    found = []
    for path in (ROOT / "tests").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr == "importorskip" and node.args and isinstance(node.args[0], ast.Constant)):
                found.append((str(path.relative_to(ROOT)), str(node.args[0].value)))
    return found


def test_every_required_distribution_is_installed():
    missing = []
    for dist in sorted(required_distributions()):
        try:
            metadata.version(dist)
        except metadata.PackageNotFoundError:
            missing.append(dist)
    assert missing == []


def test_no_test_skips_a_required_package():
    required = required_distributions()
    providers = metadata.packages_distributions()
    hard = [(path, module) for path, module in skipped_imports()
            if {_normal(d) for d in providers.get(module.split(".")[0], [])} & required]
    assert hard == [], f"import these plainly: {hard}"
