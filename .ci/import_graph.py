"""Count import cycles and core → plugin imports (issue 11's figures).

Run: python .ci/import_graph.py   (prints the counts, and each cycle / offending import).
Every import counts, also those inside functions and under `if TYPE_CHECKING:`.
"""

from __future__ import annotations

import sys
from pathlib import Path

import grimp
import networkx as nx

PLUGIN_PREFIXES = ("pvt_planner_", "pvt_coarse_", "pvt_sun_", "pvt_rover_", "pvt_recon_")
PLUGINS_DIR = Path(__file__).resolve().parents[1] / "plugins"


def plugin_packages() -> list[str]:
    return sorted(p.name for p in PLUGINS_DIR.iterdir() if (p / "__init__.py").is_file())


def import_graph() -> nx.DiGraph:
    graph = grimp.build_graph("pvt_app", *plugin_packages(), cache_dir=None)
    digraph = nx.DiGraph()
    for module in graph.modules:
        for imported in graph.find_modules_directly_imported_by(module):
            digraph.add_edge(module, imported)
    return digraph


def cycles(digraph: nx.DiGraph) -> list[list[str]]:
    """Groups of modules that import each other (strongly connected, more than one)."""
    return sorted(sorted(c) for c in nx.strongly_connected_components(digraph) if len(c) > 1)


def core_to_plugin(digraph: nx.DiGraph) -> list[tuple[str, str]]:
    return sorted((a, b) for a, b in digraph.edges if a.startswith("pvt_app") and b.startswith(PLUGIN_PREFIXES))


def main() -> int:
    digraph = import_graph()
    found = cycles(digraph)
    print(f"import cycles (strongly connected groups): {len(found)}, "
          f"modules in them: {sum(len(c) for c in found)}")
    for cycle in found:
        print("  cycle:", " ".join(cycle))
    offending = core_to_plugin(digraph)
    print(f"core -> plugin imports: {len(offending)}")
    for module, imported in offending:
        print(f"  {module} -> {imported}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
