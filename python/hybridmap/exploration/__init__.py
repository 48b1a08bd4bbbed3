"""Frontier exploration on the hybrid map (paper §II-D–F, Fig. 3) and on the global-grid
baseline, as a state machine over the events of the C++ step loop.

* :mod:`.machine` — states, events, the (state, event) -> handler table, transitions;
* :mod:`.goals` — goals, their kinds, the goals set aside;
* :mod:`.frontiers` — frontier groups of a patch turned into reachable goals;
* :mod:`.strategies` — how goals are chosen (the paper's rule, nearest frontier, explore_lite);
* :mod:`.explorer` — what both explorers share; :mod:`.hybrid` and :mod:`.baseline` — the two.
"""

from __future__ import annotations

from .baseline import GlobalExplorer
from .explorer import Explorer
from .goals import Goal, GoalKind, SetAside
from .hybrid import HybridExplorer
from .machine import HANDLERS, Event, State, StateMachine
from .strategies import Candidate, ExploreLite, NearestFrontier, PaperStrategy, Strategy

__all__ = [
    "HANDLERS",
    "Candidate",
    "Event",
    "ExploreLite",
    "Explorer",
    "GlobalExplorer",
    "Goal",
    "GoalKind",
    "HybridExplorer",
    "NearestFrontier",
    "PaperStrategy",
    "SetAside",
    "State",
    "StateMachine",
    "Strategy",
]
