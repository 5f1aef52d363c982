"""Strict JSON reading: standard JSON only (no NaN, Infinity), finite numbers of sane size,
errors naming the file and line with a short excerpt."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from pvt_app.boundary import reading
from pvt_app.errors import InputError, excerpt

MAX_DIGITS = 30  # an integer longer than this is no count, index or seed pvt can use


class _Refused(ValueError):
    def __init__(self, what: str) -> None:
        super().__init__(what)
        self.what = what


def _constant(name: str) -> Any:
    raise _Refused(f"expected a finite number, got {name}")


def _float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _Refused(f"expected a finite number, got {excerpt(text, 30)}")
    return value


def _int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_DIGITS:
        raise _Refused(f"expected a number of at most {MAX_DIGITS} digits, got one of {len(text)}")
    return int(text)


def loads_strict(text: str, source: str | Path) -> Any:
    """Parse `text` (the contents of `source`) as strict JSON."""
    with reading(source):
        try:
            return json.loads(text, parse_constant=_constant, parse_float=_float, parse_int=_int)
        except _Refused as exc:
            raise InputError(source, None, exc.what) from None
        except json.JSONDecodeError as exc:
            raise InputError(source, f"line {exc.lineno}", f"expected JSON ({exc.msg})") from None
