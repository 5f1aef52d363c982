"""What several commands share: the site's world and instance from a path or name, printing."""

from __future__ import annotations

import argparse
from typing import Any

DEFAULT_SITE = "simple-pit"


def load_world(site: str):  # type: ignore[no-untyped-def]
    from pvt_app.site import load_site
    from pvt_app.world import build_world
    from pvt_app.world.instance import world_instance

    world = build_world(load_site(site))
    return world, world_instance(world)


def load_instance(path: str):  # type: ignore[no-untyped-def]
    """An `.optwind.json` file, or a site (file or built-in name) built on the fly."""
    from pvt_app.optwind.instance import load_instance as read_instance

    if path.endswith(".json"):
        return read_instance(path)
    return load_world(path)[1]


def site_world(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    """The site's world and instance, started where `--start` says (as `pvt plan --start`)."""
    from pvt_app.planning.run import with_start

    world, inst = load_world(args.site)
    return world, with_start(inst, args.start)


def emit(args: argparse.Namespace, data: dict[str, Any], text: str) -> None:
    from pvt_app.commands.output import emit_result

    emit_result(data, text, as_json=getattr(args, "json", False), output=getattr(args, "output", None))
