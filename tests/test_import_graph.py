"""The import graph has no cycle and no core → plugin import (issue 11; CI also runs the
import-linter contracts of pyproject.toml)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / ".ci" / "import_graph.py"


@pytest.fixture(scope="module")
def graph_tools():  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location("import_graph", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module, module.import_graph()


def test_no_module_imports_itself_round_a_cycle(graph_tools):  # type: ignore[no-untyped-def]
    tools, digraph = graph_tools
    assert tools.cycles(digraph) == []


def test_the_core_imports_no_plugin(graph_tools):  # type: ignore[no-untyped-def]
    tools, digraph = graph_tools
    assert len(tools.plugin_packages()) >= 11 and digraph.number_of_nodes() > 100  # the graph was really built
    assert tools.core_to_plugin(digraph) == []
