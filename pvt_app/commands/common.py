"""What several commands share: a site opened once from a path or name, printing."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pvt_app.optwind.instance import Instance
    from pvt_app.world.project import Project

DEFAULT_SITE = "simple-pit"


def open_project(site: str) -> Project:
    """The site (file or built-in name) opened once: loaded site, world, instance."""
    from pvt_app.world.project import open_world

    return open_world(site)


def load_instance(path: str) -> Instance:
    """An `.optwind.json` file, or a site (file or built-in name) built on the fly."""
    from pvt_app.optwind.instance import load_instance as read_instance

    if path.endswith(".json"):
        return read_instance(path)
    return open_project(path).instance


def site_project(args: argparse.Namespace) -> Project:
    """`--site` opened, its instance started where `--start` says (as `pvt plan --start`)."""
    return open_project(args.site).starting_at(args.start)


def emit(args: argparse.Namespace, data: dict[str, Any], text: str) -> None:
    from pvt_app.commands.output import emit_result

    emit_result(data, text, as_json=getattr(args, "json", False), output=getattr(args, "output", None))
