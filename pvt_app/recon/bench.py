"""`pvt bench recon`: how long the pycolmap reconstruction takes for N images.

The images are rendered once by the simulated rover: N views drawn (seed 0) from the
(division, position, face) nodes where a face is visible and lit, at the given pixel
count. Each image count is then reconstructed (SfM route, exhaustive matching, 2 threads,
then the dense step) `repeat` times and the median wall-clock and CPU times (all threads
of the process) reported with the dense step's share, the images registered and the
points made (dense, and sparse). With `--workdir`, a rendering
of the same views left there by an earlier run is reused.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np


def bench_views(world: Any, n: int, seed: int = 0) -> list[tuple[int, int, int]]:
    """n (face, division, position) views where the face is visible and lit, drawn
    without replacement (with replacement only if there are fewer than n)."""
    from pvt_app.recon.experiment import seeing_nodes

    nodes = [(face, t, pos) for face in range(len(world.faces)) for t, pos in seeing_nodes(world, face)]
    rng = np.random.default_rng(seed)
    picked = rng.choice(len(nodes), n, replace=len(nodes) < n)
    return [nodes[i] for i in picked]


def bench_recon(site: str, counts: list[int], pixels: str, repeat: int = 1, workdir: str | None = None,
                max_features: int = 4096) -> dict[str, Any]:
    if workdir is None:
        with tempfile.TemporaryDirectory(prefix="pvt-bench-recon-") as tmp:
            return _bench(site, counts, pixels, repeat, Path(tmp), max_features)
    return _bench(site, counts, pixels, repeat, Path(workdir), max_features)


def _bench(site: str, counts: list[int], pixels: str, repeat: int, work: Path, max_features: int) -> dict[str, Any]:
    from pvt_recon_colmap.pipeline import reconstruct_run

    from pvt_app.optwind.plan import Plan
    from pvt_app.optwind.value import score_plan
    from pvt_app.recon.experiment import render_random_views
    from pvt_app.rover.execute import parse_pixels
    from pvt_app.site import load_site
    from pvt_app.world import build_world
    from pvt_app.world.instance import world_instance

    world = build_world(load_site(site))
    inst = world_instance(world)
    plan = Plan(())
    views = bench_views(world, max(counts))
    t0 = time.perf_counter()
    names = _rendered(work / "run", views, pixels)
    if names is None:
        names = render_random_views(world, inst, plan, score_plan(inst, plan), 0, parse_pixels(pixels), views,
                                    work / "run", None)
    render_s = time.perf_counter() - t0
    rows = []
    for n in counts:
        runs, cpu = [], []
        for _ in range(repeat):
            c0 = time.process_time()  # all threads of this process: independent of other load
            runs.append(reconstruct_run(work / "run", work / f"model{n}", images=names[:n], max_features=max_features))
            cpu.append(time.process_time() - c0)
        rows.append({"images": n, "median_s": statistics.median(r["seconds"] for r in runs),
                     "seconds": [r["seconds"] for r in runs], "median_cpu_s": statistics.median(cpu),
                     "median_dense_s": statistics.median(r["dense_seconds"] for r in runs),
                     "registered": runs[-1]["registered_images"], "points": runs[-1]["points"],
                     "sparse_points": runs[-1]["sparse_points"]})
    return {"site": site, "pixels": pixels, "max_features": max_features, "threads": 2, "repeat": repeat,
            "render_s": render_s, "rows": rows}


def _rendered(run_dir: Path, views: list[tuple[int, int, int]], pixels: str) -> list[str] | None:
    """The image names of an earlier rendering of the same views in `run_dir` (a kept
    `--workdir`), or None."""
    import json

    from pvt_app.recon.runfile import load_run

    if not (run_dir / "run.json").is_file():
        return None
    run = load_run(run_dir)
    meta = json.loads((run_dir / "run.json").read_text())
    same = [(c.face, c.stop) for c in run.captures] == [(f, k) for k, (f, _, _) in enumerate(views)]
    size = f"{meta['camera']['width']}x{meta['camera']['height']}"
    return [c.image for c in run.captures] if same and size == pixels else None


def bench_recon_text(result: dict[str, Any]) -> str:
    lines = [f"site {result['site']}  {result['pixels']}  ≤{result['max_features']} SIFT features  "
             f"{result['threads']} threads  repeat {result['repeat']}  (rendering took {result['render_s']:.0f} s)",
             f"{'images':>6} {'median s':>9} {'dense s':>8} {'CPU s':>7} {'s/image':>8} {'registered':>10} "
             f"{'points':>8} {'sparse':>7}"]
    for r in result["rows"]:
        lines.append(f"{r['images']:>6} {r['median_s']:>9.1f} {r['median_dense_s']:>8.1f} {r['median_cpu_s']:>7.1f} "
                     f"{r['median_s'] / r['images']:>8.2f} {r['registered']:>10} {r['points']:>8} "
                     f"{r['sparse_points']:>7}")
    return "\n".join(lines)
