"""The app's small settings file: recently opened sites and sessions.

Kept at `$XDG_CONFIG_HOME/pvt/settings.json` (default `~/.config/pvt/settings.json`),
written atomically, read strictly (a broken file is reported, never silently rewritten).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, ValidationError

from pvt_app.errors import InputError, key_path
from pvt_app.files.atomic import write_json_atomic

SETTINGS_FORMAT = "pvt-settings/1"
MAX_RECENT = 10


class _SettingsFile(BaseModel):
    model_config = ConfigDict(extra="forbid")
    format: Literal["pvt-settings/1"]
    recent_sites: list[str] = []
    recent_sessions: list[str] = []


@dataclass(frozen=True)
class Settings:
    recent_sites: tuple[str, ...] = ()
    recent_sessions: tuple[str, ...] = ()

    def with_recent_site(self, path: str | Path) -> Settings:
        return replace(self, recent_sites=_push(self.recent_sites, str(Path(path).resolve())))

    def with_recent_session(self, path: str | Path) -> Settings:
        return replace(self, recent_sessions=_push(self.recent_sessions, str(Path(path).resolve())))


def _push(items: tuple[str, ...], item: str) -> tuple[str, ...]:
    return (item, *[i for i in items if i != item])[:MAX_RECENT]


def settings_path() -> Path:
    base = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(base) / "pvt" / "settings.json"


def load_settings(path: Path | None = None) -> Settings:
    """The settings, or defaults when there is no file yet. A broken file is an InputError."""
    path = path or settings_path()
    if not path.exists():
        return Settings()
    try:
        data = json.loads(path.read_text())
        spec = _SettingsFile.model_validate(data)
    except json.JSONDecodeError as exc:
        raise InputError(path, f"line {exc.lineno}", f"expected JSON ({exc.msg})") from None
    except ValidationError as exc:
        err = exc.errors()[0]
        raise InputError(path, key_path(err["loc"]), err["msg"]) from None
    return Settings(tuple(spec.recent_sites), tuple(spec.recent_sessions))


def save_settings(settings: Settings, path: Path | None = None) -> Path:
    return write_json_atomic(path or settings_path(), {
        "format": SETTINGS_FORMAT,
        "recent_sites": list(settings.recent_sites),
        "recent_sessions": list(settings.recent_sessions),
    })
