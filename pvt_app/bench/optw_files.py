"""Readers for the public OPTW and OP benchmark files as explicit-node OPTWIND instances.

The files and their conventions are described in `../shared/benchmarks/optw/FORMAT.md`:

- OPTW (`solomon/`, `cordeau/`, `solomon50/`): node 0 is the depot, customers 1..N. Travel
  time = Euclidean distance truncated to 1 decimal (Solomon) or 2 decimals (Cordeau, `pr*`);
  service starts in [O, C] and may finish after C; back at the depot by its closing time Tmax.
- OP (`op/`): point 0 is the start, point 1 the end, no windows; line 1 holds the budget.
  Distances are plain Euclidean.

An instance has one position per file node (position i = node i), one face per scoring
node (step = cap = its score) and one explicit node per scoring node whose view earns that
face. Nodes with zero score are dropped (no OPTW customer in the public files has one; the
OP start and end points have score 0 and are positions only). Rover speed is 1, so travel
time equals distance.
"""

from __future__ import annotations

import csv
import math
import os
import re
from decimal import Decimal, InvalidOperation
from pathlib import Path
from typing import Any

from pvt_app.errors import InputError
from pvt_app.optwind.instance import Instance, instance_from_dict

#: Benchmark family of each file name pattern; a file matching none is not a benchmark.
FAMILY_PATTERNS = (
    (re.compile(r"^(c|r|rc)([12])\d\d$"), "{0}{1}"),
    (re.compile(r"^pr\d\d$"), "pr"),
    (re.compile(r"^50_(c|r|rc)1\d\d$"), "50_{0}1"),
    (re.compile(r"^tsiligirides_problem_(\d)_budget_\d+$"), "tsiligirides_{0}"),
    (re.compile(r"^set_(\d+)_\d+_\d+$"), "chao_{0}"),
)
FAMILY_ORDER = ("c1", "c2", "r1", "r2", "rc1", "rc2", "pr", "50_c1", "50_r1", "50_rc1",
                "tsiligirides_1", "tsiligirides_2", "tsiligirides_3", "chao_64", "chao_66")
OP_FAMILIES = ("tsiligirides_", "chao_")
OPTW_DIR_ENV = "PVT_OPTW_DIR"


def family_of(name: str) -> str | None:
    """'c101' → 'c1', 'pr07' → 'pr', '50_rc103' → '50_rc1', 'set_64_1_15' → 'chao_64'."""
    for pattern, template in FAMILY_PATTERNS:
        match = pattern.match(name)
        if match:
            return template.format(*match.groups())
    return None


def is_op(family: str) -> bool:
    return family.startswith(OP_FAMILIES)


def truncation_decimals(name: str) -> int:
    """Decimals kept of each distance: 2 for Cordeau (`pr*`), 1 for Solomon (FORMAT.md §3)."""
    return 2 if name.startswith("pr") else 1


# ---------------------------------------------------------------------------------------
# OPTW files


def _rows(path: Path) -> list[tuple[int, list[str]]]:
    """(line number, tokens) of the non-blank lines."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise InputError(path, None, "file not found") from None
    return [(n, line.split()) for n, line in enumerate(text.splitlines(), 1) if line.strip()]


def _number(path: Path, line: int, token: str, what: str) -> Decimal:
    try:
        value = Decimal(token)
    except InvalidOperation:
        raise InputError(path, f"line {line}", f"{what}: expected a number, got {token!r}") from None
    if not value.is_finite():
        raise InputError(path, f"line {line}", f"{what}: expected a finite number, got {token!r}")
    return value


def truncated_distances(xy: list[tuple[Decimal, Decimal]], decimals: int) -> list[list[int]]:
    """Euclidean distances truncated to `decimals`, as integers in units of 10^-decimals.

    Exact: coordinates become integers in their own smallest unit 10^-k, and
    floor(10^t · e) = isqrt(S · 10^(2t)) // 10^k with S the squared integer distance.
    """
    k = max(max(-x.as_tuple().exponent, -y.as_tuple().exponent, 0) for x, y in xy)  # type: ignore[operator]
    ints = [(int(x.scaleb(k)), int(y.scaleb(k))) for x, y in xy]
    lift, unit = 10 ** (2 * decimals), 10**k
    return [[math.isqrt(((ax - bx) ** 2 + (ay - by) ** 2) * lift) // unit for bx, by in ints]
            for ax, ay in ints]


def read_optw(path: str | Path, decimals: int | None = None) -> Instance:
    """An OPTW file (`i x y d S f a L1..La O C` per node) as an OPTWIND instance.

    `decimals` is the distance truncation; by default from the name (`pr*` 2, else 1).
    Times and distances are in the file's units; the time budget is the depot's closing time.
    """
    path = Path(path)
    rows = _rows(path)
    if len(rows) < 3:
        raise InputError(path, None, "expected a `k v N t` line, a `D Q` line and node lines")
    line, head = rows[0]
    if len(head) < 3 or not head[2].isdigit():
        raise InputError(path, f"line {line}", f"expected `k v N t` with N a whole number, got {' '.join(head)!r}")
    n = int(head[2])
    nodes = rows[2:]
    if len(nodes) != n + 1:
        raise InputError(path, None, f"expected N+1 = {n + 1} node lines (N = {n} customers), got {len(nodes)}")
    parsed = [_optw_node(path, line, tokens, i) for i, (line, tokens) in enumerate(nodes)]
    name = path.stem
    decimals = truncation_decimals(name) if decimals is None else decimals
    dist = truncated_distances([(p["x"], p["y"]) for p in parsed], decimals)
    return instance_from_dict(_optw_doc(name, parsed, dist, decimals), str(path))


def _optw_node(path: Path, line: int, t: list[str], index: int) -> dict[str, Decimal]:
    where = f"line {line}"
    if len(t) < 9 or not t[6].lstrip("-").isdigit() or len(t) != 9 + int(t[6]):
        raise InputError(path, where, f"expected `i x y d S f a L1..La O C` (9 + a tokens), got {len(t)} tokens")
    if t[0] != str(index):
        raise InputError(path, where, f"expected node index {index}, got {t[0]}")
    node = {key: _number(path, line, t[k], key) for key, k in
            (("x", 1), ("y", 2), ("d", 3), ("S", 4), ("O", -2), ("C", -1))}
    if node["C"] < node["O"] or node["d"] < 0 or node["S"] < 0:
        raise InputError(path, where, "expected O <= C, d >= 0 and S >= 0")
    if index == 0 and node["O"] != 0:
        raise InputError(path, where, f"expected the depot to open at 0, got {node['O']}")
    return node


def _optw_doc(name: str, nodes: list[dict[str, Decimal]], dist: list[list[int]], decimals: int) -> dict[str, Any]:
    unit = 10**decimals
    customers = [(i, n) for i, n in enumerate(nodes) if i > 0 and n["S"] > 0]
    return {
        "format": "optwind/1",
        "name": name,
        "positions": {"count": len(nodes), "dist": [[d / unit for d in row] for row in dist],
                      "start": 0, "end": 0, "names": ["depot"] + [str(i) for i in range(1, len(nodes))],
                      # truncated distances are the benchmark's definition, off by up to a unit
                      "triangle_inequality": "as-given"},
        "faces": [{"step": float(n["S"]), "cap": float(n["S"]), "name": f"customer {i}"} for i, n in customers],
        "nodes": [
            {"position": i, "open_s": float(n["O"]), "close_s": float(n["C"]), "service_s": float(n["d"]),
             "views": [{"face": k, "score": float(n["S"])}]}
            for k, (i, n) in enumerate(customers)
        ],
        "rover": {"speed_mps": 1.0, "time_budget_s": float(nodes[0]["C"])},
    }


# ---------------------------------------------------------------------------------------
# OP files


def read_op(path: str | Path) -> Instance:
    """A plain OP file (`Tmax P`, then `x y S` per point; point 0 starts, point 1 ends) as
    an OPTWIND instance: windows [0, Tmax], no service time, time budget Tmax, speed 1.

    Each file holds one budget, so one file is one instance.
    """
    path = Path(path)
    rows = _rows(path)
    if len(rows) < 3:
        raise InputError(path, None, "expected a `Tmax P` line and at least a start and an end point")
    line, head = rows[0]
    tmax = float(_number(path, line, head[0], "Tmax"))
    if tmax <= 0:
        raise InputError(path, f"line {line}", f"Tmax: expected a positive budget, got {head[0]}")
    points = []
    for line, t in rows[1:]:
        if len(t) != 3:
            raise InputError(path, f"line {line}", f"expected `x y S`, got {len(t)} tokens")
        points.append(tuple(float(_number(path, line, v, k)) for v, k in zip(t, "xyS")))
    dist = [[math.hypot(ax - bx, ay - by) for bx, by, _ in points] for ax, ay, _ in points]
    scoring = [(i, s) for i, (_, _, s) in enumerate(points) if i > 1 and s > 0]
    return instance_from_dict({
        "format": "optwind/1",
        "name": path.stem,
        "positions": {"count": len(points), "dist": dist, "start": 0, "end": 1,
                      "names": ["start", "end"] + [str(i) for i in range(2, len(points))]},
        "faces": [{"step": s, "cap": s, "name": f"point {i}"} for i, s in scoring],
        "nodes": [{"position": i, "open_s": 0.0, "close_s": tmax, "service_s": 0.0,
                   "views": [{"face": k, "score": s}]} for k, (i, s) in enumerate(scoring)],
        "rover": {"speed_mps": 1.0, "time_budget_s": tmax},
    }, str(path))


def read_instance(path: str | Path) -> Instance:
    """Either reader, chosen by the file's name (see `family_of`)."""
    path = Path(path)
    family = family_of(path.stem)
    if family is None:
        raise InputError(path, None, "not a known OPTW or OP benchmark file name (c101, pr01, set_64_1_15, ...)")
    return read_op(path) if is_op(family) else read_optw(path)


# ---------------------------------------------------------------------------------------
# The folder


def benchmark_sets(root: str | Path) -> dict[str, list[Path]]:
    """Benchmark files under `root` (the `optw` folder or any subfolder) by family, in
    FAMILY_ORDER, each family's files sorted by name. Files of other names are ignored."""
    root = Path(root)
    if not root.is_dir():
        raise InputError(root, None, "expected a folder of OPTW benchmark files")
    found: dict[str, list[Path]] = {}
    for path in sorted(root.rglob("*.txt")):
        family = family_of(path.stem)
        if family is not None:
            found.setdefault(family, []).append(path)
    rank = {f: i for i, f in enumerate(FAMILY_ORDER)}
    return {f: found[f] for f in sorted(found, key=lambda f: (rank.get(f, len(rank)), f))}


def _find_upward(root: Path, filename: str) -> Path | None:
    for folder in (root, *root.parents[:2]):
        if (folder / filename).is_file():
            return folder / filename
    return None


def read_reference(root: str | Path, filename: str = "bks.csv", column: str = "bks") -> dict[str, float]:
    """Instance name → value of `column` in `filename` (found in `root` or up to two folders
    above it, so a subfolder such as `optw/solomon` works too). Empty if there is none."""
    path = _find_upward(Path(root).resolve(), filename)
    if path is None:
        return {}
    with path.open(newline="") as f:
        return {row["instance"]: float(row[column]) for row in csv.DictReader(f) if row.get(column)}


def read_bks(root: str | Path) -> dict[str, float]:
    """Best-known scores (m = 1) of `bks.csv`: 56 Solomon and 20 Cordeau instances."""
    return read_reference(root, "bks.csv", "bks")


def read_ils_reference(root: str | Path) -> dict[str, float]:
    """The published ILS scores of `ils_reference.csv` (Vansteenwegen et al. 2009, as
    tabulated by Gama & Fernandes)."""
    return read_reference(root, "ils_reference.csv", "ils")


def locate_optw(fallback: str | Path | None = None) -> Path | None:
    """The benchmark folder: `$PVT_OPTW_DIR` if set, else `fallback`; None if not a folder."""
    chosen = os.environ.get(OPTW_DIR_ENV) or fallback
    return Path(chosen) if chosen is not None and Path(chosen).is_dir() else None
