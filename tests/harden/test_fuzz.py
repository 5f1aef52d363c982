"""The bad-input fuzzer (tests/harden/fuzz.py): a few hundred seeded mutations of every file
kind pvt reads, each invalid by construction, must all end in exit 2 with one line naming
the file, within 10 s and 1 GB each. It runs in its own process (imports once, forks per
case) so no thread of the test session is forked."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_every_bad_file_is_one_line_and_exit_2(tmp_path: Path) -> None:
    report = tmp_path / "fuzz.json"
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "XDG_CACHE_HOME": str(tmp_path / "cache")}
    subprocess.run([sys.executable, "-m", "tests.harden.fuzz", str(report), "--seed", "16"],
                   cwd=ROOT, env=env, check=True, timeout=600)
    results = json.loads(report.read_text())["results"]
    kinds = Counter(r["kind"] for r in results)
    assert len(results) >= 300
    assert set(kinds) == {"site", "instance", "plan", "session", "run", "kml", "geojson", "tif"}
    failed = [f"{r['kind']} {r['mutation']!r}: exit {r['exit']} {r['killed'] or ''} {r['stderr'][-200:]!r}"
              for r in results if not r["ok"]]
    assert failed == []
