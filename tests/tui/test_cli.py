"""`pvt tui` on the command line: bad input is one line before any screen opens; bare `pvt`
without a terminal prints help."""

from __future__ import annotations

import subprocess
import sys


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "pvt_app.cli", *args], capture_output=True, text=True,
                          stdin=subprocess.DEVNULL, timeout=120)


def test_unknown_site_is_one_line_exit_2():
    r = run("tui", "no-such-site")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "built-in" in r.stderr


def test_run_dir_without_captures_is_refused(tmp_path):
    r = run("tui", "simple-pit", "--run", str(tmp_path))
    assert r.returncode == 2 and "capture.jsonl" in r.stderr


def test_bare_pvt_without_a_terminal_prints_help():
    r = run()
    assert r.returncode == 0 and "tui" in r.stdout and "usage: pvt" in r.stdout
