"""`pvt bench render`: rendering time for batches of pictures, serial and with two workers
(threads sharing one scene, processes with a scene each), side by side."""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

import numpy as np

from pvt_app.rover.camera import PinholeCamera, look_at


def bench_views(world: Any, count: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """`count` (camera centre, target, sun) triples cycling over the world's visible
    (position, face) pairs and its lit divisions."""
    pairs = [(l, p) for l in range(len(world.positions)) for p in np.flatnonzero(world.visible[l])]
    if not pairs:
        raise ValueError("the site has no visible (position, face) pair to render")
    out = []
    for k in range(count):
        l, p = pairs[k % len(pairs)]
        lit = np.flatnonzero(world.lit[:, p])
        t = int(lit[k % len(lit)]) if len(lit) else k % world.n_divisions
        out.append((world.cameras[l], world.faces.center[p], world.sun[t]))
    return out


def time_batch(renderer: Any, camera: PinholeCamera, views: list) -> float:  # type: ignore[type-arg]
    clock = time.perf_counter()
    for k, (center, target, sun) in enumerate(views):
        renderer.render(camera, center, look_at(center, target), sun, noise_seed=k)
    return time.perf_counter() - clock


def bench_render(site: str, pixels: tuple[int, int], counts: tuple[int, ...], repeat: int,
                 configs: tuple[tuple[str, int], ...], seed: int = 0) -> dict[str, Any]:
    from pvt_app.world import open_world
    from pvt_rover_sim.render import Renderer
    from pvt_rover_sim.truth import TruthSpec, truth_terrain

    world = open_world(site).world
    truth = truth_terrain(world.model, TruthSpec.for_model(world.model, world.positions), seed, site=world.loaded)
    camera = PinholeCamera.from_fov(tuple(world.site.camera.fov_deg), pixels)
    rows: list[dict[str, Any]] = []
    for backend, workers in configs:
        clock = time.perf_counter()
        with Renderer(truth, workers=workers, backend=backend) as renderer:
            setup = time.perf_counter() - clock
            time_batch(renderer, camera, bench_views(world, 1))  # warm-up (process pools start lazily)
            for count in counts:
                views = bench_views(world, count)
                runs = [time_batch(renderer, camera, views) for _ in range(repeat)]
                rows.append({"backend": backend if workers > 1 else "serial", "workers": workers,
                             "images": count, "median_s": statistics.median(runs), "runs_s": runs,
                             "setup_s": setup})
    base = {r["images"]: r["median_s"] for r in rows if r["workers"] == 1}
    for r in rows:
        r["speedup"] = base[r["images"]] / r["median_s"] if r["images"] in base else None
    return {"site": site, "pixels": list(pixels), "triangles": truth.n_triangles, "repeat": repeat, "rows": rows}


def bench_render_text(result: dict[str, Any]) -> str:
    w, h = result["pixels"]
    lines = [f"site {result['site']}, {w}x{h}, truth {result['triangles']} triangles, "
             f"median of {result['repeat']} runs",
             f"{'backend':<8} {'workers':>7} {'images':>6} {'median s':>9} {'s/image':>8} {'speed-up':>8} {'setup s':>8}"]
    for r in result["rows"]:
        speed = "" if r["speedup"] is None else f"{r['speedup']:.2f}x"
        lines.append(f"{r['backend']:<8} {r['workers']:>7} {r['images']:>6} {r['median_s']:>9.2f} "
                     f"{r['median_s'] / r['images']:>8.2f} {speed:>8} {r['setup_s']:>8.2f}")
    return "\n".join(lines)


def add_bench_render_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--site", default="simple-pit")
    p.add_argument("--pixels", default="1024x768", help="WIDTHxHEIGHT (default 1024x768)")
    p.add_argument("--images", default="16,32", help="batch sizes (default 16,32)")
    p.add_argument("--repeat", type=int, default=3, help="runs per batch; medians are reported")
    p.add_argument("--configs", default="serial:1,thread:2,process:2",
                   help="BACKEND:WORKERS list (default serial:1,thread:2,process:2)")
    p.add_argument("--json", action="store_true")
    p.add_argument("-o", "--output")


def parse_configs(text: str) -> tuple[tuple[str, int], ...]:
    from pvt_app.errors import InputError

    out = []
    for item in text.split(","):
        backend, _, workers = item.strip().partition(":")
        if backend not in ("serial", "thread", "process") or not workers.isdigit() or int(workers) < 1:
            raise InputError(None, "--configs", f"expected BACKEND:WORKERS with serial, thread or process, got {item!r}")
        out.append(("thread" if backend == "serial" else backend, 1 if backend == "serial" else int(workers)))
    return tuple(out)


def cmd_bench_render(args: argparse.Namespace) -> int:
    from pvt_app.commands.common import emit
    from pvt_app.errors import InputError
    from pvt_app.rover.execute import parse_pixels

    try:
        counts = tuple(int(x) for x in args.images.split(","))
    except ValueError:
        raise InputError(None, "--images", f"expected batch sizes such as 16,32, got {args.images!r}") from None
    pixels = parse_pixels(args.pixels)
    assert pixels is not None
    result = bench_render(args.site, pixels, counts, args.repeat, parse_configs(args.configs))
    emit(args, result, bench_render_text(result))
    return 0
