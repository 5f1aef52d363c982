"""The picture taken at a rehearsal step, in the terminal (textual-image) or as text."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from textual.containers import Vertical
from textual.widgets import Static


class Picture(Vertical):
    """Shows an image file where the terminal can, else a line saying what and why not."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.path: Path | None = None

    def compose(self):  # type: ignore[no-untyped-def]
        yield Static("", id="picture-caption")

    def show(self, path: Path | None, caption: str) -> None:
        if path == self.path and path is not None:
            return
        self.path = path
        for old in self.query(".picture-image"):
            old.remove()
        self.query_one("#picture-caption", Static).update(caption)
        if path is None:
            return
        if not path.is_file():
            self.query_one("#picture-caption", Static).update(f"{caption}\n(image file missing: {path})")
            return
        from pvt_app.rover.runstate import image_problem

        if problem := image_problem(path):  # a corrupt file is a caption, not a crash
            self.query_one("#picture-caption", Static).update(f"{caption}\n({problem})")
            return
        try:
            from textual_image.widget import Image
        except Exception as exc:  # no textual-image, or the terminal cannot be probed
            self.query_one("#picture-caption", Static).update(f"{caption}\n(cannot show images here: {exc})")
            return
        self.mount(Image(str(path), classes="picture-image"))
