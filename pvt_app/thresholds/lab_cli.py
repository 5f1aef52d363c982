"""`pvt thresholds lab`: placeholder until the renderer is merged (see lab.py)."""

from __future__ import annotations

import argparse


def add_lab_arguments(sp: argparse.ArgumentParser) -> None:
    sp.add_argument("--seed", type=int, default=0)
    sp.add_argument("--json", action="store_true")


def cmd_lab(args: argparse.Namespace) -> int:
    from pvt_app.errors import InputError

    raise InputError("pvt thresholds lab", None, "the in-silico lab needs the pvt_rover_sim renderer")
