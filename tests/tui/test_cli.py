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


def test_rehearse_prints_the_scorers_values(tmp_path):
    from pvt_app.files.atomic import write_json_atomic
    from pvt_app.optwind.plan import plan_to_dict
    from pvt_app.planning.run import run_planner
    from pvt_app.site import load_site
    from pvt_app.world import build_world
    from pvt_app.world.instance import world_instance

    inst = world_instance(build_world(load_site("simple-pit")))
    result = run_planner("greedy", inst)
    write_json_atomic(tmp_path / "p.json", plan_to_dict(result.plan, inst))
    r = run("rehearse", str(tmp_path / "p.json"), "--site", "simple-pit")
    assert r.returncode == 0, r.stderr
    last = r.stdout.strip().splitlines()[-1]
    assert "end of the day" in last and last.endswith(f"{result.score.value_pct:6.2f}".strip())
    assert r.stdout.count("image face") == result.score.n_views
