"""How commands join `pvt`: the core's command modules and the plugins' `pvt_register_commands`
hook add theirs through one `CommandRegister`, which refuses a name already taken."""

from __future__ import annotations

import argparse
from collections.abc import Callable

#: A command's handler: the parsed arguments in, the exit status out.
Handler = Callable[[argparse.Namespace], int]


class CommandRegister:
    """Adds `pvt NAME` commands and `pvt GROUP NAME` sub-commands to the parser."""

    def __init__(self, subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
        self._sub = subparsers
        self._parsers: dict[str, argparse.ArgumentParser] = {}
        self._groups: dict[str, argparse._SubParsersAction] = {}  # type: ignore[type-arg]
        self.owners: dict[str, str] = {}
        self.current_owner = "pvt"

    def add(self, name: str, run: Handler | None, help: str, *, group: str | None = None,
            description: str | None = None) -> argparse.ArgumentParser:
        """`pvt NAME` (or `pvt GROUP NAME`); `run=None` makes a group whose bare use prints its
        help and exits 2. Returns the command's parser for its arguments."""
        key = f"{group} {name}" if group else name
        if key in self.owners:
            raise ValueError(f"command {key!r} from {self.current_owner} is already added by {self.owners[key]}")
        sub = self._sub if group is None else self._group(group)
        parser = sub.add_parser(name, help=help, description=description or help)
        parser.set_defaults(func=run or (lambda _args: _print_help(parser)))
        self._parsers[key] = parser
        self.owners[key] = self.current_owner
        return parser

    def _group(self, name: str) -> argparse._SubParsersAction:  # type: ignore[type-arg]
        """The sub-commands of command `name`; a command that has none yet gains them."""
        if name not in self._groups:
            if name not in self._parsers:
                raise ValueError(f"{self.current_owner} adds to command group {name!r}, which does not exist")
            dest = f"{name.replace('-', '_')}_command"
            self._groups[name] = self._parsers[name].add_subparsers(dest=dest, metavar=name.upper())
        return self._groups[name]


def _print_help(parser: argparse.ArgumentParser) -> int:
    """`pvt GROUP` without its sub-command: the group's help, exit 2."""
    parser.print_help()
    return 2
