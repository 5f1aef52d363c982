"""The error boundary: every exception that reaches it becomes one line on stderr and an
exit code from one table (docs/guide.md, "Exit codes"). `--debug` adds the traceback.

| code | meaning                                                                    |
|------|----------------------------------------------------------------------------|
| 0    | done                                                                       |
| 1    | ran but produced no result (no plan found, `score --strict`, internal bug) |
| 2    | bad input: a file, a key, an option (a directory or undecodable file too)  |
| 3    | I/O error while writing: disk full, read-only, permission                  |
| 4    | a plugin misbehaved (raised, exited, returned garbage, ignored its limit)   |
| 130  | interrupted (Ctrl-C)                                                        |

Loaders wrap their parsing in `reading(path)`, so whatever goes wrong inside (a
UnicodeDecodeError, a KeyError deep in a parser, a MemoryError) is bad input naming the file.
"""

from __future__ import annotations

import errno
import signal
import sys
import threading
import traceback
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from pvt_app.errors import InputError, OutputError, PlanError, PluginFault, shorten

OK, NO_RESULT, BAD_INPUT, OUTPUT_FAILED, PLUGIN_FAULT, INTERRUPTED = 0, 1, 2, 3, 4, 130
EXIT_CODES = {OK: "done", NO_RESULT: "ran but produced no result", BAD_INPUT: "bad input",
              OUTPUT_FAILED: "I/O error while writing", PLUGIN_FAULT: "plugin fault",
              INTERRUPTED: "interrupted"}

# errno values that mean "the input is not there / not a file" (exit 2); the other OSErrors
# reaching the boundary happened while writing (exit 3): reads are wrapped by `reading`.
_INPUT_ERRNOS = {errno.ENOENT, errno.EISDIR, errno.ENOTDIR, errno.ENAMETOOLONG, errno.ELOOP}
_CLASSES: list[tuple[type[BaseException], int, str]] = [
    (InputError, BAD_INPUT, "error"),
    (OutputError, OUTPUT_FAILED, "error"),
    (PluginFault, PLUGIN_FAULT, "plugin fault"),
    (PlanError, NO_RESULT, "planner failed"),
]


def register(kind: type[BaseException], code: int, label: str) -> None:
    """Another module's error class (e.g. ReconstructionError → 1, 'reconstruction failed')."""
    if not any(k is kind for k, _, _ in _CLASSES):
        _CLASSES.append((kind, code, label))


def _os_error(exc: OSError) -> tuple[int, str]:
    where = f"{exc.filename}: " if exc.filename else ""
    reason = exc.strerror or type(exc).__name__
    if exc.errno in _INPUT_ERRNOS:
        return BAD_INPUT, f"error: {where}{reason}"
    return OUTPUT_FAILED, f"error: {where}cannot write ({reason})"


def classify(exc: BaseException) -> tuple[int, str]:
    """(exit code, the one line after `pvt: `) for an exception."""
    for kind, code, label in _CLASSES:
        if isinstance(exc, kind):
            return code, f"{label}: {getattr(exc, 'message', None) or exc}"
    if isinstance(exc, KeyboardInterrupt):
        return INTERRUPTED, "interrupted"
    if isinstance(exc, OSError):
        return _os_error(exc)
    if isinstance(exc, UnicodeDecodeError):
        return BAD_INPUT, f"error: input is not UTF-8 text (byte {exc.start})"
    if isinstance(exc, SystemExit):
        return PLUGIN_FAULT, f"plugin fault: something called sys.exit({exc.code!r}) before the command finished"
    return NO_RESULT, (f"internal error: {type(exc).__name__}: {shorten(str(exc), 160)} "
                       "(run with --debug for the traceback, and please report it)")


MAX_LINE = 400  # a message quotes a short excerpt of the input, never all of it


def guard(body: Callable[[], int], *, debug: bool = False) -> int:
    """Run `body` and turn whatever it raises into one line on stderr and an exit code."""
    import logging

    root = logging.getLogger()
    if not debug and not root.handlers:
        # Libraries (fastkml, …) log an error before raising it; the boundary's line says it.
        root.addHandler(logging.NullHandler())
    previous = signal.getsignal(signal.SIGINT)
    try:
        return int(body())
    except BrokenPipeError:
        return OK  # `pvt … | head`: the reader has what it wanted
    except SystemExit as exc:
        if isinstance(exc.code, int) and exc.code != 0:
            raise  # argparse's usage errors, already printed
        return _report(exc, debug)
    except BaseException as exc:  # noqa: BLE001 — this is the one place that catches all
        return _report(exc, debug)
    finally:
        if _in_main_thread() and previous is not None:
            # The caller's handler again: an in-process caller (a test, a script) must not be
            # left ignoring Ctrl-C after one command was interrupted.
            signal.signal(signal.SIGINT, previous)


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def _report(exc: BaseException, debug: bool) -> int:
    if isinstance(exc, KeyboardInterrupt) and _in_main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C while we clean up: no traceback
    code, line = classify(exc)
    if debug:
        traceback.print_exception(exc)
    line = " ".join(line.split())  # one line, whatever the message held
    print(f"pvt: {line if len(line) <= MAX_LINE else line[:MAX_LINE - 1] + '…'}", file=sys.stderr)
    return code


def run_command(fn: Callable[[Any], int], args: Any) -> int:
    """Call a command; a plugin's sys.exit(0) inside it must not look like success."""
    try:
        return int(fn(args))
    except SystemExit as exc:
        if exc.code in (0, None):
            raise PluginFault("code", "(unknown)", "called sys.exit(0) before the command finished") from None
        raise


#: pvt's own errors (and Ctrl-C): they pass the containment wrappers below unchanged.
PVT_ERRORS: tuple[type[BaseException], ...] = (InputError, OutputError, PlanError, KeyboardInterrupt)


@contextmanager
def plugin_code(kind: str, name: str, passing: tuple[type[BaseException], ...] = ()) -> Iterator[None]:
    """Plugin code runs in here: whatever it raises that is not one of pvt's own errors (or
    `passing`) is a PluginFault naming it; sys.exit() inside it too."""
    ours: tuple[type[BaseException], ...] = (*PVT_ERRORS, *passing)
    try:
        yield
    except ours:
        raise
    except SystemExit as exc:
        raise PluginFault(kind, name, f"called sys.exit({exc.code!r})") from None
    except Exception as exc:  # noqa: BLE001 — containment is the point
        raise PluginFault(kind, name, f"raised {type(exc).__name__}: {shorten(str(exc), 200)}") from exc


@contextmanager
def reading(path: str | Path, key: str | None = None, passing: tuple[type[BaseException], ...] = ()) -> Iterator[None]:
    """Anything going wrong while this file is read and checked is bad input naming it
    (except pvt's own errors and `passing`: a reader's own, already clear, problems)."""
    ours: tuple[type[BaseException], ...] = (*PVT_ERRORS, SystemExit, *passing)
    try:
        yield
    except ours:
        raise
    except UnicodeDecodeError as exc:
        raise InputError(path, key, f"expected UTF-8 text, got byte 0x{exc.object[exc.start]:02x} at offset {exc.start}") from None
    except IsADirectoryError:
        raise InputError(path, key, "expected a file, got a directory") from None
    except FileNotFoundError:
        raise InputError(path, key, "file not found") from None
    except PermissionError:
        raise InputError(path, key, "cannot read the file (permission denied)") from None
    except OSError as exc:
        raise InputError(path, key, f"cannot read the file ({exc.strerror or exc})") from None
    except MemoryError:
        raise InputError(path, key, "too large to read (out of memory); see the size limits in docs/guide.md") from None
    except RecursionError:
        raise InputError(path, key, "nested too deeply") from None
    except Exception as exc:  # noqa: BLE001 — a parser's internal error is still bad input
        raise InputError(path, key, f"could not be read ({type(exc).__name__}: {shorten(str(exc), 120)})") from None


def read_text(path: str | Path, key: str | None = None) -> str:
    """A text file as str; undecodable bytes, a directory or a missing file are InputErrors."""
    with reading(path, key):
        return Path(path).read_bytes().decode("utf-8")
