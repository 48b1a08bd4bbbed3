"""The exploration state machine (paper Fig. 3): states, the events of the C++ step loop, and
the one (state, event) -> handler table that decides what each event does.

Handlers and decisions never assign the state: they ask for transitions (`Moves.to`), and
`StateMachine.apply` makes them, logging and counting every change."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING

from .. import _core
from .goals import GoalKind

if TYPE_CHECKING:
    from .explorer import Explorer, Pose


class State(str, Enum):
    START = "START"
    LOCAL_EXPLORATION = "LOCAL_EXPLORATION"
    GLOBAL_EXPLORATION = "GLOBAL_EXPLORATION"
    MOVING_LOCAL = "MOVING_LOCAL"  # following a local path to a frontier
    MOVING_GATEWAY = "MOVING_GATEWAY"  # following a local path to cross a gateway
    LOOKING = "LOOKING"  # turning on the spot to see: the first full turn, or to face a frontier
    RECOVERY = "RECOVERY"  # half a turn on the spot after a blocked or failing goal
    MEASURING = "MEASURING"  # facing a passage a probe did not pass, standing to measure it
    DONE = "DONE"


#: States in which a decision explores the current grid first (else: the graph first).
LOCAL_FIRST = frozenset({State.START, State.LOCAL_EXPLORATION, State.MOVING_LOCAL, State.LOOKING})


class Event(str, Enum):
    """Why the C++ step loop stopped (``_core.SimEvent``), as the machine sees it."""

    GRID_CHANGED = "grid_changed"
    ARRIVED = "arrived"
    REPLAN_DUE = "replan_due"
    NO_PROGRESS = "no_progress"
    TIMEOUT = "timeout"
    BLOCKED = "blocked"
    COMMAND_DONE = "command_done"
    IDLE = "idle"

    @classmethod
    def of(cls, sim_event: _core.SimEvent) -> Event:
        return cls(sim_event.name.lower())


@dataclass
class Moves:
    """The transitions one reaction asks for, in order; `state` is where they lead."""

    state: State
    steps: list[tuple[State, str]] = field(default_factory=list)

    def to(self, new: State, why: str) -> None:
        if new != self.state:
            self.steps.append((new, why))
            self.state = new


@dataclass
class StateMachine:
    """The current state, every transition made (time, from, to, why) and their counts."""

    state: State = State.START
    log: list[tuple[float, str, str, str]] = field(default_factory=list)
    counts: Counter[str] = field(default_factory=Counter)

    def apply(self, moves: Moves, t: float) -> None:
        """The only place the state changes."""
        for new, why in moves.steps:
            self.counts[f"{self.state.value}->{new.value}"] += 1
            self.log.append((round(t, 2), self.state.value, new.value, why))
            self.state = new


class Flow(Enum):
    """What follows a handler: the common tail (stuck check, first turn, a decision when there
    is no goal), or nothing (a command or a re-planned goal is set)."""

    DECIDE = 1
    HOLD = 2


@dataclass(frozen=True)
class Step:
    """One event as the handlers see it."""

    event: Event
    pose: Pose
    key: tuple[int, int] | None


Handler = Callable[["Explorer", Moves, Step], Flow]


def _grid_changed(ex: Explorer, moves: Moves, step: Step) -> Flow:
    if step.key is not None:
        ex.enter_grid(moves, step.key, step.pose)
    return Flow.DECIDE


def _arrived(ex: Explorer, moves: Moves, step: Step) -> Flow:
    goal = ex.goal
    if goal is None:
        return Flow.DECIDE
    if goal.kind is GoalKind.GATEWAY and goal.node is not None:
        # At the crossing point without having changed grid: this gateway does not take the
        # robot across (no second try).
        ex.crossing_failed(goal.node)
    ex.note_arrival()
    command = ex.look_command(goal, step.pose)
    if command is None:
        moves.to(State.LOCAL_EXPLORATION, "goal reached")
        return Flow.DECIDE
    moves.to(State.LOOKING, "goal reached: face the frontier")
    ex.command = command
    return Flow.HOLD


def _blocked(ex: Explorer, moves: Moves, step: Step) -> Flow:
    ex.start_recovery(moves, "no opening")
    return Flow.HOLD


def _failing(ex: Explorer, moves: Moves, step: Step) -> Flow:
    """No progress, or the goal's time is up: give the goal up; several in a row: recover."""
    repeated = ex.progress.failures >= ex.tuning.recovery_after
    if ex.goal is not None:
        if step.event is Event.NO_PROGRESS:
            why = ex.fail_goal(step.event.value, step.pose)
        else:
            ex.give_up(step.event.value, step.pose)
            why = f"goal given up ({step.event.value})"
        if not repeated:
            moves.to(State.LOCAL_EXPLORATION, why)
    if repeated:
        ex.start_recovery(moves, "goals keep failing")
        return Flow.HOLD
    return Flow.DECIDE


def _looked(ex: Explorer, moves: Moves, step: Step) -> Flow:
    moves.to(State.LOCAL_EXPLORATION, "looked round")
    return Flow.DECIDE


def _measured(ex: Explorer, moves: Moves, step: Step) -> Flow:
    """Facing the passage: stand and scan it; the scans taken: measure it (`Explorer.measure`)."""
    if ex.stand_to_measure():
        return Flow.HOLD
    moves.to(State.LOCAL_EXPLORATION, ex.measure(step.pose))
    return Flow.DECIDE


def _recovered(ex: Explorer, moves: Moves, step: Step) -> Flow:
    """The recovery turn is done. A goal VFH+ found no opening towards is set aside (DESIGN §3:
    a stuck robot recovers, then sets the goal aside)."""
    why = "recovered"
    if ex.goal is not None:
        why = f"recovered; {ex.fail_goal('blocked', step.pose)}"
    moves.to(State.LOCAL_EXPLORATION, why)
    return Flow.DECIDE


def _replan(ex: Explorer, moves: Moves, step: Step) -> Flow:
    """Re-decide a frontier goal (unless it holds: `Explorer.goal_holds`), re-plan a fallback
    goal; a gateway leg and a probe are never re-planned."""
    old = ex.goal
    if old is None or old.kind in (GoalKind.GATEWAY, GoalKind.PROBE):
        return Flow.DECIDE
    if old.kind is GoalKind.FALLBACK:
        ex.timed_plan(lambda: ex.replan_fallback(moves, step.pose))
    elif not ex.goal_holds(step.pose):
        ex.timed_plan(lambda: ex.redecide(moves, step.pose))
    ex.keep_progress = ex.goal is not None and ex.goal.same_place(old, ex.tuning.same_goal_m)
    return Flow.HOLD


def _idle(ex: Explorer, moves: Moves, step: Step) -> Flow:
    return Flow.DECIDE


#: (state, event) -> handler; a state of None is the handler in every other state.
HANDLERS: dict[tuple[State | None, Event], Handler] = {
    (None, Event.GRID_CHANGED): _grid_changed,
    (None, Event.ARRIVED): _arrived,
    (None, Event.BLOCKED): _blocked,
    (None, Event.NO_PROGRESS): _failing,
    (None, Event.TIMEOUT): _failing,
    (State.LOOKING, Event.COMMAND_DONE): _looked,
    (State.MEASURING, Event.COMMAND_DONE): _measured,
    (None, Event.COMMAND_DONE): _recovered,
    (None, Event.REPLAN_DUE): _replan,
    (None, Event.IDLE): _idle,
}


def handler_for(state: State, event: Event) -> Handler:
    return HANDLERS.get((state, event)) or HANDLERS[(None, event)]


def tail(ex: Explorer, moves: Moves, pose: Pose) -> None:
    """After most events: end a stuck run, make the first full turn, or decide a new goal."""
    if ex.progress.stuck(ex.t, ex.cfg):
        ex.stuck = True
        ex.goal = None
        moves.to(State.DONE, "stuck")
        return
    if moves.state is State.START:
        # A first turn on the spot: the laser sees 180 degrees, the map starts with all around.
        ex.command = ex.full_turn()
        moves.to(State.LOOKING, "first turn")
        return
    if ex.goal is None and ex.measure_at is not None:
        # A probe did not pass a passage the map may draw too narrow: measure it first.
        ex.start_measure(moves, pose)
        return
    if ex.goal is None:
        ex.timed_plan(lambda: ex.decide(moves, pose))
