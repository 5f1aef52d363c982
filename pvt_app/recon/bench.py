"""`pvt bench recon`: how long the pycolmap reconstruction takes for N images.

The images are rendered once by the rover driver (`--driver`, default the simulated rover;
reconstructed by `--reconstructor`, default colmap): N views drawn (seed 0) from the
(division, position, face) nodes where a face is visible and lit, at the given pixel
count. Each image count is then reconstructed (SfM route, exhaustive matching, 2 threads,
then the dense step) `repeat` times and the median wall-clock and CPU times (all threads
of the process) reported with the dense step's share, the images registered and the
points made (dense, and sparse). With `--workdir`, a rendering
left there by an earlier run is reused when its product key matches: the same site file and
files it references, the same plugin versions, views and pixels (`pvt_app.files.cache`).
"""

from __future__ import annotations

import json
import statistics
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pvt_app.errors import InputError

if TYPE_CHECKING:
    from pvt_app.recon.experiment import Backends
    from pvt_app.world.project import Project


def bench_views(world: Any, n: int, seed: int = 0) -> list[tuple[int, int, int]]:
    """n (face, division, position) views where the face is visible and lit, drawn
    without replacement (with replacement only if there are fewer than n)."""
    from pvt_app.recon.experiment import seeing_nodes

    nodes = [(face, t, pos) for face in range(len(world.faces)) for t, pos in seeing_nodes(world, face)]
    rng = np.random.default_rng(seed)
    picked = rng.choice(len(nodes), n, replace=len(nodes) < n)
    return [nodes[i] for i in picked]


def bench_recon(project: Project, counts: list[int], pixels: str, repeat: int = 1, workdir: str | None = None,
                max_features: int = 4096, driver: str = "sim", reconstructor: str = "colmap") -> dict[str, Any]:
    from pvt_app.recon.experiment import Backends

    backends = Backends(project, driver, reconstructor)
    if workdir is None:
        with tempfile.TemporaryDirectory(prefix="pvt-bench-recon-") as tmp:
            return _bench(backends, counts, pixels, repeat, Path(tmp), max_features)
    return _bench(backends, counts, pixels, repeat, Path(workdir), max_features)


def _bench(backends: Backends, counts: list[int], pixels: str, repeat: int, work: Path,
           max_features: int) -> dict[str, Any]:
    from pvt_app.files.cache import product_key
    from pvt_app.optwind.plan import Plan
    from pvt_app.optwind.value import score_plan
    from pvt_app.recon.experiment import render_random_views
    from pvt_app.recon.reconstruct import run_reconstructor
    from pvt_app.rover.contract import RENDER_VIEW
    from pvt_app.rover.execute import parse_pixels

    project = backends.project
    world, inst = project.world, project.instance
    plan = Plan(())
    views = bench_views(world, max(counts))
    driver = backends.driver_plugin((RENDER_VIEW,), "the reconstruction benchmark")
    # a kept --workdir's pictures are reused only if made from the same site files, plugins and views
    key = product_key(project.loaded, driver, views=views, pixels=pixels, seed=0)
    t0 = time.perf_counter()
    names = _rendered(work / "run", key)
    if names is None:
        names = render_random_views(backends, plan, score_plan(inst, plan), 0, parse_pixels(pixels), views,
                                    work / "run", None, meta={"product_key": key})
    render_s = time.perf_counter() - t0
    rows = []
    for n in counts:
        runs, cpu = [], []
        for _ in range(repeat):
            c0 = time.process_time()  # all threads of this process: independent of other load
            runs.append(run_reconstructor(backends.reconstructor, work / "run", work / f"model{n}", project.host,
                                          images=names[:n], max_features=max_features))
            cpu.append(time.process_time() - c0)
        rows.append({"images": n, "median_s": statistics.median(r["seconds"] for r in runs),
                     "seconds": [r["seconds"] for r in runs], "median_cpu_s": statistics.median(cpu),
                     "median_dense_s": statistics.median(r.get("dense_seconds", 0.0) for r in runs),
                     "registered": runs[-1]["registered_images"], "points": runs[-1]["points"],
                     "sparse_points": runs[-1].get("sparse_points", runs[-1]["points"])})
    return {"site": project.name, "pixels": pixels, "max_features": max_features, "threads": 2, "repeat": repeat,
            "render_s": render_s, "rows": rows}


def _rendered(run_dir: Path, key: str) -> list[str] | None:
    """The image names of an earlier, complete rendering in `run_dir` (a kept `--workdir`)
    made under the same product key, or None (missing, other key, or unreadable)."""
    from pvt_app.recon.runfile import load_run

    try:
        meta = json.loads((run_dir / "run.json").read_text())
        if meta.get("product_key") != key or meta.get("status") != "complete":
            return None
        names = [c.image for c in load_run(run_dir).captures]
    except (OSError, ValueError, KeyError, InputError):
        return None
    return names if all((run_dir / n).is_file() for n in names) else None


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
