"""Plans side by side: value, expected value, views, path length, time; sortable."""

from __future__ import annotations

from typing import Any

from textual.widgets import DataTable

COLUMNS = (("sel", " "), ("label", "plan"), ("value", "value %"), ("expected", "exp. value %"),
           ("views", "views"), ("path", "path (m)"), ("time", "time (s)"), ("feasible", "feasible"),
           ("note", "note"))
SORTABLE = ("label", "value", "expected", "views", "path", "time")


class CompareTable(DataTable):
    """Rows keyed by the plan's index in the workspace."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(cursor_type="row", zebra_stripes=True, **kwargs)
        self.sort_column: str | None = None
        self.sort_reverse = False

    def on_mount(self) -> None:
        self._add_columns()

    def _add_columns(self) -> None:
        for key, label in COLUMNS:
            arrow = ("▼" if self.sort_reverse else "▲") if key == self.sort_column else ""
            self.add_column(f"{label} {arrow}" if arrow else label, key=key)

    def show(self, plans: list[Any], selected: int | None) -> None:
        keep = self.cursor_row
        self.clear(columns=True)  # the sorted column's header carries the arrow
        self._add_columns()
        order = list(range(len(plans)))
        column = self.sort_column
        if column:
            order.sort(key=lambda i: _sort_value(plans[i], column), reverse=self.sort_reverse)
        for i in order:
            e, s = plans[i], plans[i].score
            self.add_row("▶" if i == selected else "", e.label, f"{s.value_pct:.1f}", f"{s.expected_value_pct:.1f}",
                         str(s.n_views), f"{s.path_length_m:.0f}", f"{e.seconds:.2f}",
                         "yes" if s.feasible else "NO", e.note, key=str(i))
        if plans:
            self.move_cursor(row=min(keep, len(plans) - 1))

    def cycle_sort(self, column: str | None = None) -> str:
        """Sort by `column` (again: reverse), or by the next sortable column."""
        if column is None:
            at = SORTABLE.index(self.sort_column) + 1 if self.sort_column in SORTABLE else 0
            column, self.sort_reverse = SORTABLE[at % len(SORTABLE)], column_default_reverse(SORTABLE[at % len(SORTABLE)])
        elif column == self.sort_column:
            self.sort_reverse = not self.sort_reverse
        else:
            self.sort_reverse = column_default_reverse(column)
        self.sort_column = column
        return column

    def plan_index_at_cursor(self) -> int | None:
        if self.row_count == 0:
            return None
        key = self.coordinate_to_cell_key(self.cursor_coordinate).row_key
        return int(str(key.value))


def column_title(column: str) -> str:
    """The header a column key is shown under ('label' is shown as 'plan')."""
    return dict(COLUMNS)[column]


def column_default_reverse(column: str) -> bool:
    """Best first: higher value and views first, shorter paths and times first."""
    return column in ("value", "expected", "views")


def _sort_value(entry: Any, column: str) -> Any:
    s = entry.score
    return {"label": entry.label, "value": s.value_pct, "expected": s.expected_value_pct,
            "views": s.n_views, "path": s.path_length_m, "time": entry.seconds}[column]
