"""The bad-input fuzzer: seeded mutations of site, instance, plan, session and run files (and
the KML, GeoJSON and TIFF files a site points at). Every mutation is invalid by
construction, so every case must end in exit 2 with one line on stderr naming the file.

Run as `python -m tests.harden.fuzz OUT.json [--seed N] [--cases N]`: it imports pvt once,
then forks one child per case (fast, and a case cannot disturb the next). A case that
runs longer than 10 s or grows past 1 GB of resident memory is killed and counts as a
failure: that catches hangs and bombs. The report lists every case and its outcome.
"""

from __future__ import annotations

import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from pvt_app import boundary, cli  # noqa: F401 — imported before forking: children start warm
from pvt_app.recon.runfile import load_run
from pvt_app.report.timeline import load_captures
from pvt_app.site import loader  # noqa: F401
from pvt_app.state.session import read_session_file, session_from_dict

ROOT = Path(__file__).resolve().parents[2]
SITES = ROOT / "sites"
TIME_LIMIT_S = 10.0
RSS_LIMIT_KB = 1024 * 1024
DIRECTORY = object()  # a file's content: make a directory where the file should be


@dataclass
class Case:
    kind: str
    mutation: str
    target: str  # the file (relative to the case folder) that is wrong
    files: dict[str, Any] = field(default_factory=dict)  # relative path → bytes, or DIRECTORY
    argv: list[str] | None = None  # a pvt command line, or
    body: Callable[[Path], int] | None = None  # a loader run in the case folder


# ------------------------------------------------------------------------------ mutations


def byte_mutations(rng: random.Random, data: bytes, closing: bytes) -> list[tuple[str, Any]]:
    """Mutations of a file's bytes that no reader may accept."""
    cut_before = data.rfind(closing)
    cut = rng.randrange(1, max(2, cut_before))
    at = rng.randrange(0, len(data))
    return [
        ("utf-16", data.decode().encode("utf-16")),
        ("byte 0xff", data[:at] + b"\xff" + data[at:]),
        ("latin-1", data.decode().replace("e", "\u00e9", 1).encode("latin-1", errors="replace")),
        (f"truncated at {cut}", data[:cut]),
        ("directory", DIRECTORY),
        ("empty", b""),
        ("garbage", bytes(rng.randrange(256) for _ in range(rng.randrange(1, 200))) + b"\xff"),
    ]


def leaves(doc: Any, path: tuple[Any, ...] = ()) -> list[tuple[tuple[Any, ...], Any]]:
    """(path, value) of every number (not bool) in a document, outside free-form `meta`."""
    out: list[tuple[tuple[Any, ...], Any]] = []
    if isinstance(doc, dict):
        for k, v in doc.items():
            if k not in ("meta", "properties"):
                out += leaves(v, (*path, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += leaves(v, (*path, i))
    elif isinstance(doc, int | float) and not isinstance(doc, bool):
        out.append((path, doc))
    return out


def put(doc: Any, path: tuple[Any, ...], value: Any) -> Any:
    doc = json.loads(json.dumps(doc))
    here = doc
    for k in path[:-1]:
        here = here[k]
    here[path[-1]] = value
    return doc


BAD_NUMBERS_JSON = ["NaN", "Infinity", "-Infinity", "1e999", "9" * 5000, '"banana"', "[]", '{"x": 1}']


def json_value_mutations(rng: random.Random, doc: Any, n: int) -> list[tuple[str, bytes]]:
    out = []
    numbers = leaves(doc)
    for _ in range(n):
        path, _ = rng.choice(numbers)
        token = rng.choice(BAD_NUMBERS_JSON)
        marker = "MARK_7f3a"
        text = json.dumps(put(doc, path, marker)).replace(json.dumps(marker), token)
        out.append((f"{'.'.join(map(str, path))} = {token[:12]}", text.encode()))
    strict = [p for p, v in _dicts(doc)]
    for _ in range(max(1, n // 4)):
        path = rng.choice(strict)
        here = json.loads(json.dumps(doc))
        target = here
        for k in path:
            target = target[k]
        target["zz_unknown"] = 1
        out.append((f"unknown key at {'.'.join(map(str, path)) or 'top'}", json.dumps(here).encode()))
    return out


def _dicts(doc: Any, path: tuple[Any, ...] = ()) -> list[tuple[tuple[Any, ...], dict[str, Any]]]:
    out: list[tuple[tuple[Any, ...], dict[str, Any]]] = []
    if isinstance(doc, dict):
        out.append((path, doc))
        for k, v in doc.items():
            if k not in ("meta", "properties"):
                out += _dicts(v, (*path, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += _dicts(v, (*path, i))
    return out


def bomb(depth: int) -> str:
    lines = ['l0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for d in range(1, depth + 1):
        lines.append(f"l{d}: &l{d} [" + ", ".join([f"*l{d - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


def site_text_mutations(rng: random.Random, text: str) -> list[tuple[str, str]]:
    doc = yaml.safe_load(text)
    rover_at = text.index("\nrover:")
    out = [
        ("divisions: yes", text.replace("divisions: 5", "divisions: yes")),
        ("angular: on", text.replace("angular: 6", "angular: on")),
        ("duplicate rover", text + "rover: {speed_mps: 1.0}\n"),
        ("duplicate key in a mapping", text.replace("depth_m: 20", "depth_m: 20, depth_m: 30")),
        ("undefined alias", text.replace("depth_m: 20", "depth_m: *nothing")),
        ("python tag", text.replace("depth_m: 20", "depth_m: !!python/object/apply:os.system ['true']")),
        ("name ../x", text.replace("name: simple-pit", "name: ../x")),
        ("name /tmp/x", text.replace("name: simple-pit", "name: /tmp/x")),
        ("name a/b", text.replace("name: simple-pit", "name: a/b")),
        ("mission.start banana", text.replace("  divisions: 5", "  divisions: 5\n  start: banana")),
        ("tab indent", text.replace("  divisions: 5", "\tdivisions: 5")),
        ("unclosed flow", text.replace("{type: cylinder", "{type: cylinder, [")),
        ("top-level list", "- 1\n- 2\n"),
        ("top-level scalar", "42\n"),
        (f"cut before rover at {rover_at}", text[: rng.randrange(1, rover_at)]),
        ("6000 listed positions", text.replace("positions: {mode: synthesize, margin: 0.5}",
                                                "positions:\n  mode: list\n  points: ["
                                                + ", ".join(f"[{i}, 0]" for i in range(6000)) + "]")),
    ]
    for depth in (6, 7, 9):
        out.append((f"alias bomb depth {depth}", bomb(depth) + text.replace("description:", f"x: *l{depth}\ndescription:")))
        out.append((f"alias bomb in description, depth {depth}",
                    bomb(depth) + text.replace("description: Thesis", f"description: *l{depth}\nold: Thesis")))
    for key, old in (("divisions", "divisions: 5"), ("angular", "angular: 6"), ("vertical", "vertical: 1")):
        for power in rng.sample(range(4, 13), 3):
            out.append((f"{key}: 10^{power}", text.replace(old, f"{key}: {10 ** power}")))
    out.append(("pixels 10^5 square", text.replace("pixels: [1024, 768]", "pixels: [100000, 100000]")))
    numbers = leaves(doc)
    for _ in range(40):
        path, _ = rng.choice(numbers)
        token = rng.choice([".nan", ".inf", "-.inf", "inf", "NaN", "banana", "[1, 2]", "{a: 1}", "'1e999'", "1e999"])
        body = yaml.safe_dump(put(doc, path, "MARK_7f3a"), sort_keys=False, allow_unicode=True)
        assert body.count("MARK_7f3a") == 1
        body = body.replace("MARK_7f3a", token)
        out.append((f"{'.'.join(map(str, path))} = {token}", body))
    for section in rng.sample(["rover", "mission", "camera", "faces", "scores", "location"], 3):
        out.append((f"unknown key in {section}", yaml.safe_dump(put(doc, (section, "zz_unknown"), 1), sort_keys=False)))
    return out


# ------------------------------------------------------------------------------ bases


def _pvt(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "pvt_app.cli", *args], check=True, capture_output=True)


def base_files(work: Path) -> dict[str, bytes]:
    """Valid files to mutate: a site, its instance and a plan (made by pvt in a separate
    process, so this one has started no ray-casting threads before it forks)."""
    _pvt("instance", "simple-pit", "-o", str(work / "base.optwind.json"))
    _pvt("plan", str(work / "base.optwind.json"), "--planner", "greedy", "-o", str(work / "base.plan.json"))
    plan = json.loads((work / "base.plan.json").read_text())
    session = {"format": "pvt-session/1", "site": "simple-pit", "run_dir": None,
               "plans": [{"label": "greedy", "seconds": 0.1, "note": "", "plan": plan}],
               "selected": 0, "rehearsal_step": 0}
    return {"site": (SITES / "simple-pit.yaml").read_bytes(), "instance": (work / "base.optwind.json").read_bytes(),
            "plan": (work / "base.plan.json").read_bytes(), "session": json.dumps(session, indent=1).encode()}


def run_files() -> dict[str, Any]:
    """A small, valid `pvt-run/1` directory (two pictures)."""
    from io import BytesIO

    from PIL import Image

    buffer = BytesIO()
    Image.new("L", (8, 8)).save(buffer, format="PNG")
    camera = {"width": 8, "height": 8, "fx": 10.0, "fy": 10.0, "cx": 4.0, "cy": 4.0}
    meta = {"format": "pvt-run/1", "site": None, "plan": None, "camera": camera, "status": "complete",
            "fault": None, "faults": [], "images": 2}
    events = [{"event": "capture", "stop": k, "position": k, "face": k, "image": f"images/s{k:03d}_f{k:03d}.png",
               "t_s": 60.0 * k, "utc": None, "sun": [0.0, 0.0, 1.0], "center": [float(k), 0.0, 1.5],
               "R_cam_to_world": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]} for k in range(2)]
    return {"run/run.json": json.dumps(meta, indent=1).encode(),
            "run/capture.jsonl": "".join(json.dumps(e) + "\n" for e in events).encode(),
            **{f"run/{e['image']}": buffer.getvalue() for e in events}, "run/truth.ply": b"ply\n"}


GEO_SITE = """name: geo-fuzz
body: moon
location: {lat_deg: 44.96, lon_deg: 25.61}
mission: {start_after_sunrise: 24h, duration: 300h, divisions: 4}
coarse_model: COARSE
faces: {angular: 8, vertical: 1}
positions: {mode: ring, count: 8, distance_from_edge_m: 5}
rover: {speed_mps: 0.05, min_approach_m: 2}
"""


def geo_files() -> dict[str, bytes]:
    import io

    import numpy as np
    import tifffile

    ring = [(44.96 + 0.0004 * np.cos(t), 25.61 + 0.0006 * np.sin(t)) for t in np.linspace(0, 2 * np.pi, 12)[:-1]]
    pts = [*ring, ring[0]]
    coords = " ".join(f"{lon:.9f},{lat:.9f},0" for lat, lon in pts)
    kml = ('<?xml version="1.0" encoding="UTF-8"?>\n<kml xmlns="http://www.opengis.net/kml/2.2"><Document>'
           f"<Placemark><name>pit</name><Polygon><outerBoundaryIs><LinearRing><coordinates>{coords}"
           "</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark></Document></kml>\n")
    geojson = json.dumps({"type": "Feature", "properties": {"name": "pit"},
                          "geometry": {"type": "Polygon", "coordinates": [[[lon, lat] for lat, lon in pts]]}})
    heights = np.load(SITES / "dem-pit.npy").astype("float32")
    tif = io.BytesIO()
    tifffile.imwrite(tif, heights, extratags=[(33550, "d", 3, (1.0, 1.0, 0.0), False)])
    return {"kml": kml.encode(), "geojson": geojson.encode(), "tif": tif.getvalue()}


def _site_for(name: str) -> str:
    if name.endswith(".tif"):
        coarse = f"{{type: dem, path: {name}, trim_radius_m: 26, face_m: 3}}"
    else:
        coarse = f"{{type: geo-outline, path: {name}, depth_m: 20}}"
    return GEO_SITE.replace("COARSE", coarse)


# ------------------------------------------------------------------------------ cases


def _session_body(inst_path: Path) -> Callable[[Path], int]:
    def body(folder: Path) -> int:
        from pvt_app.optwind.instance import load_instance

        data = read_session_file(folder / "case.pvt-session.json")
        session_from_dict(data, load_instance(inst_path), str(folder / "case.pvt-session.json"))
        return 0
    return body


def _run_body(folder: Path) -> int:
    load_run(folder / "run")
    load_captures(folder / "run")
    return 0


def make_cases(seed: int, work: Path) -> list[Case]:
    rng = random.Random(seed)
    base = base_files(work)
    inst_path = work / "base.optwind.json"
    cases: list[Case] = []

    site = base["site"]
    for name, data in byte_mutations(rng, site, b"\nrover:"):
        cases.append(Case("site", name, "case.yaml", {"case.yaml": data}, ["world", "case.yaml"]))
    for name, text in site_text_mutations(rng, site.decode()):
        cases.append(Case("site", name, "case.yaml", {"case.yaml": text.encode()}, ["world", "case.yaml"]))

    for kind, argv, target in (("instance", ["score", "case.optwind.json", str(work / "base.plan.json")], "case.optwind.json"),
                               ("plan", ["score", str(inst_path), "case.plan.json"], "case.plan.json")):
        data = base[kind]
        doc = json.loads(data)
        mutations = byte_mutations(rng, data, b"}") + json_value_mutations(rng, doc, 40)
        if kind == "plan":
            for key, value in (("division", -1), ("division", 10**6), ("position", 10**6), ("faces", [10**6]), ("faces", [-1])):
                mutations.append((f"stops[0].{key} = {value}", json.dumps(put(doc, ("stops", 0, key), value)).encode()))
        else:
            mutations.append(("positions.count 10^9", json.dumps(put(doc, ("positions", "count"), 10**9)).encode()))
        for name, mutated in mutations:
            cases.append(Case(kind, name, target, {target: mutated}, argv))

    session = base["session"]
    doc = json.loads(session)
    mutations = byte_mutations(rng, session, b"}") + json_value_mutations(rng, doc, 30)
    mutations += [("selected 10^6", json.dumps(put(doc, ("selected",), 10**6)).encode()),
                  ("format pvt-session/9", json.dumps(put(doc, ("format",), "pvt-session/9")).encode())]
    for name, mutated in mutations:
        cases.append(Case("session", name, "case.pvt-session.json", {"case.pvt-session.json": mutated},
                          body=_session_body(inst_path)))

    run = run_files()
    meta, log = run["run/run.json"], run["run/capture.jsonl"]
    lines = log.decode().splitlines(keepends=True)
    run_mutations: list[tuple[str, str, Any]] = [("run/run.json", n, d) for n, d in byte_mutations(rng, meta, b"}")]
    run_mutations += [("run/run.json", n, d) for n, d in json_value_mutations(rng, json.loads(meta), 12)
                      if "unknown key" not in n]  # run.json is open to new keys by design
    run_mutations += [("run/run.json", "format pvt-run/9", meta.replace(b"pvt-run/1", b"pvt-run/9"))]
    first = json.loads(lines[0])
    for image in ("../../outside.png", "/etc/passwd", "images/../../x.png", None, 7):
        bad = json.dumps({**first, "image": image}) + "\n"
        run_mutations.append(("run/capture.jsonl", f"image {image!r}", (bad + "".join(lines[1:])).encode()))
    run_mutations += [
        ("run/capture.jsonl", "byte 0xff", log[:10] + b"\xff" + log[10:]),
        ("run/capture.jsonl", "utf-16", log.decode().encode("utf-16")),
        ("run/capture.jsonl", "a list line", b"[1, 2]\n" + log),
        ("run/capture.jsonl", "directory", DIRECTORY),
        ("run/capture.jsonl", "center of 2", (json.dumps({**first, "center": [1, 2]}) + "\n" + "".join(lines[1:])).encode()),
    ]
    for target, name, data in run_mutations:
        cases.append(Case("run", name, target, {**run, target: data}, body=_run_body))

    geo = geo_files()
    for suffix, closing in (("kml", b"</kml>"), ("geojson", b"}"), ("tif", b"")):
        name = f"outline.{suffix}" if suffix != "tif" else "dem.tif"
        data = geo[suffix]
        mutated: list[tuple[str, Any]] = []
        for _ in range(6):
            cut = rng.randrange(1, data.rfind(closing) if closing else len(data) - 1)
            mutated.append((f"truncated at {cut}", data[:cut]))
        mutated += [("directory", DIRECTORY), ("empty", b"")]
        if suffix == "geojson":
            doc = json.loads(data)
            mutated += [("object coordinates", json.dumps(put(doc, ("geometry", "coordinates"), [{"0": [1, 2]}])).encode()),
                        ("object points", json.dumps(put(doc, ("geometry", "coordinates", 0), [{"a": 1}, {"b": 2}])).encode()),
                        ("string coordinates", json.dumps(put(doc, ("geometry", "coordinates"), "x")).encode()),
                        ("NaN", data.replace(b"25.6", b"NaN", 1))]
        if suffix == "kml":
            mutated += [("byte 0xff", data.replace(b"<name>", b"<name>\xff")),
                        ("letters in coordinates", data.replace(b",0 ", b",zz ", 1))]
        if suffix == "tif":
            import io

            import numpy as np
            import tifffile

            heights = np.load(SITES / "dem-pit.npy").astype("float32")
            for scale in ((0.0, 0.0, 0.0), (float("inf"), 1.0, 0.0), (-1.0, -1.0, 0.0)):
                buffer = io.BytesIO()
                tifffile.imwrite(buffer, heights, extratags=[(33550, "d", 3, scale, False)])
                mutated.append((f"pixel scale {scale[:2]}", buffer.getvalue()))
        for mname, mdata in mutated:
            cases.append(Case(suffix, mname, name, {"case.yaml": _site_for(name).encode(), name: mdata},
                              ["world", "case.yaml"]))
    return cases


# ------------------------------------------------------------------------------ running


def _write(folder: Path, files: dict[str, Any]) -> None:
    for rel, data in files.items():
        path = folder / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        if data is DIRECTORY:
            path.mkdir()
        else:
            path.write_bytes(data)


def _child(case: Case, folder: Path) -> None:
    err = os.open(folder / ".stderr", os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
    out = os.open(os.devnull, os.O_WRONLY)
    os.dup2(err, 2)
    os.dup2(out, 1)
    code = 99
    try:
        os.chdir(folder)
        if case.argv is not None:
            code = cli.main(case.argv)
        else:
            body = case.body
            assert body is not None
            code = boundary.guard(lambda: body(folder))
    finally:
        sys.stderr.flush()
        os._exit(code)


def _rss_kb(pid: int) -> int:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except (OSError, ValueError):
        pass
    return 0


def run_case(case: Case, folder: Path) -> dict[str, Any]:
    _write(folder, case.files)
    started = time.monotonic()
    pid = os.fork()
    if pid == 0:
        _child(case, folder)
    peak, killed, status = 0, None, 0
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        peak = max(peak, _rss_kb(pid))
        if time.monotonic() - started > TIME_LIMIT_S:
            killed = f"over {TIME_LIMIT_S:g} s"
        elif peak > RSS_LIMIT_KB:
            killed = f"over {RSS_LIMIT_KB // 1024} MB resident"
        if killed:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            break
        time.sleep(0.005)
    stderr = (folder / ".stderr").read_text(errors="replace") if (folder / ".stderr").exists() else ""
    lines = stderr.strip().splitlines()
    code = os.waitstatus_to_exitcode(status) if not killed else None
    target_name = Path(case.target).name
    ok = (killed is None and code == 2 and len(lines) == 1 and lines[0].startswith("pvt: error: ")
          and target_name in lines[0])
    return {"kind": case.kind, "mutation": case.mutation, "target": case.target, "exit": code,
            "killed": killed, "seconds": round(time.monotonic() - started, 3), "peak_rss_mb": peak // 1024,
            "stderr": stderr[-400:], "ok": ok}


def warm_up() -> None:
    """Everything a case imports, imported once here: the children fork from a warm process."""
    import pvt_app.optwind.textout  # noqa: F401
    import pvt_app.optwind.value  # noqa: F401
    import pvt_app.world.instance  # noqa: F401
    import pvt_app.world.summary  # noqa: F401
    from pvt_app.plugins import default_host

    cli.build_parser()
    host = default_host()
    for kind in ("coarse_models", "sun_models", "planners"):
        host.registry(kind)
    import pvt_coarse_geo.outlines  # noqa: F401
    import pvt_coarse_geo.rasters  # noqa: F401
    import tifffile  # noqa: F401


def main(argv: list[str]) -> int:
    out = Path(argv[0])
    warm_up()
    seed = int(argv[argv.index("--seed") + 1]) if "--seed" in argv else 16
    work = Path(tempfile.mkdtemp(prefix="pvt-fuzz-"))
    try:
        cases = make_cases(seed, work)
        if "--cases" in argv:
            cases = cases[: int(argv[argv.index("--cases") + 1])]
        results = []
        for i, case in enumerate(cases):
            folder = work / f"case-{i:04d}"
            folder.mkdir()
            results.append(run_case(case, folder))
            shutil.rmtree(folder, ignore_errors=True)
        out.write_text(json.dumps({"seed": seed, "cases": len(results), "results": results}, indent=1))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
