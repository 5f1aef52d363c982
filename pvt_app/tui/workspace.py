"""What the app is working on: the site, its World and instance, the plans side by side,
the selected plan and the rehearsal position. Plain Python; screens read it and the app
changes it in answer to messages."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan, Stop
from pvt_app.optwind.value import PlanScore, score_plan
from pvt_app.report.timeline import Timeline, build_timeline, load_captures
from pvt_app.state.session import SavedPlan, Session

if TYPE_CHECKING:
    from pvt_app.site.contract import LoadedSite
    from pvt_app.world.build import World


@dataclass(frozen=True)
class PlanEntry:
    """A plan in the comparison, scored by the one value function."""

    label: str
    plan: Plan
    score: PlanScore
    seconds: float = 0.0
    note: str = ""

    @property
    def edited(self) -> bool:
        return self.label.endswith("(edited)")


class Workspace:
    def __init__(self) -> None:
        self.site_path: Path | None = None
        self.loaded: LoadedSite | None = None
        self.world: World | None = None
        self.inst: Instance | None = None
        self.plans: list[PlanEntry] = []
        self.selected: int | None = None
        self.step = 0
        self.run_dir: Path | None = None
        self.captures: dict[tuple[int, int], Path] = {}
        self._timeline: tuple[int | None, Plan, Timeline] | None = None  # (selected, plan, its timeline)

    # -- the site -----------------------------------------------------------------------
    def set_world(self, loaded: LoadedSite, world: World, inst: Instance) -> int:
        """Use a newly built world; plans made for another instance are dropped (count returned)."""
        dropped = 0
        if self.inst is not None and self.inst.hash != inst.hash:
            dropped = len(self.plans)
            self.plans, self.selected, self.step = [], None, 0
        self.site_path, self.loaded, self.world, self.inst = loaded.path, loaded, world, inst
        self._timeline = None
        return dropped

    def set_run_dir(self, run_dir: str | Path | None) -> None:
        self.run_dir = Path(run_dir) if run_dir else None
        self.captures = load_captures(self.run_dir) if self.run_dir else {}

    # -- plans --------------------------------------------------------------------------
    def score(self, plan: Plan) -> PlanScore:
        assert self.inst is not None
        return score_plan(self.inst, plan)

    def add_plan(self, label: str, plan: Plan, seconds: float = 0.0, note: str = "") -> int:
        self.plans.append(PlanEntry(label, plan, self.score(plan), seconds, note))
        return len(self.plans) - 1

    def remove_plan(self, index: int) -> None:
        del self.plans[index]
        if self.selected is not None:
            self.selected = None if self.selected == index else self.selected - (self.selected > index)

    def select(self, index: int | None) -> None:
        if index != self.selected:
            self.selected, self.step = index, 0

    @property
    def current(self) -> PlanEntry | None:
        return None if self.selected is None else self.plans[self.selected]

    def edit_current(self, stops: tuple[Stop, ...]) -> PlanEntry:
        """Replace the selected plan's stops; the first edit of a planner's plan makes an
        '(edited)' copy so the original stays in the comparison."""
        entry = self.current
        assert entry is not None and self.selected is not None
        plan = replace(entry.plan, stops=stops)
        if entry.edited:
            self.plans[self.selected] = PlanEntry(entry.label, plan, self.score(plan), entry.seconds, "by hand")
        else:
            self.selected = self.add_plan(f"{entry.label} (edited)", plan, 0.0, "by hand")
        self._timeline = None
        return self.plans[self.selected]

    # -- rehearsal ----------------------------------------------------------------------
    def timeline(self) -> Timeline | None:
        entry = self.current
        if entry is None or self.world is None or self.inst is None:
            return None
        if self._timeline is None or self._timeline[:2] != (self.selected, entry.plan):
            self._timeline = (self.selected, entry.plan,
                              build_timeline(self.world, self.inst, entry.plan, entry.score))
        return self._timeline[2]

    # -- sessions -----------------------------------------------------------------------
    def to_session(self) -> Session:
        return Session(
            str(self.site_path), tuple(SavedPlan(p.label, p.plan, p.seconds, p.note) for p in self.plans),
            self.selected, self.step, str(self.run_dir) if self.run_dir else None,
        )

    def restore(self, session: Session) -> None:
        self.plans = []
        for saved in session.plans:
            self.add_plan(saved.label, saved.plan, saved.seconds, saved.note)
        self.selected, self.step = session.selected, session.rehearsal_step
        self._timeline = None
