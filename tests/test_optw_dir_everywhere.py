"""`$PVT_OPTW_DIR` is honoured by every test that reads the OPTW benchmarks: each one that
names the default folder finds it through `locate_optw`, which reads the variable first.
(tests/planning/test_ils.py once built the path itself and skipped when it was elsewhere.)"""

from __future__ import annotations

import re
from pathlib import Path

from pvt_app.bench.optw_files import OPTW_DIR_ENV, locate_optw

TESTS = Path(__file__).resolve().parent
DEFAULT_FOLDER = re.compile(r'"benchmarks"\s*/\s*"optw"|benchmarks/optw[\'"]')


def test_every_test_naming_the_benchmark_folder_locates_it_through_the_variable():
    naming = [p for p in TESTS.rglob("*.py") if p != Path(__file__) and DEFAULT_FOLDER.search(p.read_text())]
    assert naming, "expected some tests to read the OPTW benchmarks"
    ignoring = [str(p.relative_to(TESTS)) for p in naming if "locate_optw(" not in p.read_text()]
    assert ignoring == [], f"these build the OPTW path without ${OPTW_DIR_ENV}: {ignoring}"


def test_locate_optw_prefers_the_variable(tmp_path, monkeypatch):
    monkeypatch.setenv(OPTW_DIR_ENV, str(tmp_path))
    assert locate_optw(tmp_path / "elsewhere") == tmp_path
    monkeypatch.delenv(OPTW_DIR_ENV)
    assert locate_optw(tmp_path / "elsewhere") is None and locate_optw(tmp_path) == tmp_path
