"""`--help` and `--version` are answers, not failures: exit 0, and nothing on stderr.

The error boundary counts a `sys.exit(0)` inside a command as a plugin fault; argparse's own
exits while parsing must not reach it (they did once: `pvt --help` exited 4).
"""

from __future__ import annotations

import pytest

from pvt_app.cli import main


@pytest.mark.parametrize("argv", [["--help"], ["--version"], ["world", "--help"], ["bench", "optw", "--help"],
                                  ["export-pddl", "--help"]])
def test_help_and_version_exit_0_quietly(capsys, argv):
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert captured.out.strip()
    assert captured.err == ""


def test_a_usage_error_is_exit_2_with_the_usage(capsys):
    assert main(["world", "simple-pit", "--no-such-flag"]) == 2
    assert "unrecognized arguments: --no-such-flag" in capsys.readouterr().err
