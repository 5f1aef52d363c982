"""Count import cycles and core → plugin imports (issue 11's figures).

Run: python .ci/import_graph.py   (prints the counts, and each cycle / offending import)
"""

from __future__ import annotations

import sys

import grimp
import networkx as nx

PLUGIN_PREFIXES = ("pvt_planner_", "pvt_coarse_", "pvt_sun_", "pvt_rover_", "pvt_recon_")
PLUGINS = ["pvt_coarse_basic", "pvt_coarse_geo", "pvt_planner_exact", "pvt_planner_greedy",
           "pvt_planner_ils", "pvt_planner_pddl", "pvt_planner_tointrep", "pvt_recon_colmap",
           "pvt_rover_sim", "pvt_sun_analytic", "pvt_sun_spice"]


def main() -> int:
    graph = grimp.build_graph("pvt_app", *PLUGINS, cache_dir=None)
    digraph = nx.DiGraph()
    core_to_plugin = []
    for module in graph.modules:
        for imported in graph.find_modules_directly_imported_by(module):
            digraph.add_edge(module, imported)
            if module.startswith("pvt_app") and imported.startswith(PLUGIN_PREFIXES):
                core_to_plugin.append((module, imported))
    # a cycle = a strongly connected component of more than one module
    cycles = [sorted(c) for c in nx.strongly_connected_components(digraph) if len(c) > 1]
    print(f"import cycles (strongly connected groups): {len(cycles)}, "
          f"modules in them: {sum(len(c) for c in cycles)}")
    for cycle in cycles:
        print("  cycle:", " ".join(cycle))
    print(f"core -> plugin imports: {len(core_to_plugin)}")
    for module, imported in sorted(core_to_plugin):
        print(f"  {module} -> {imported}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
