"""What the nodes reported on /diagnostics: mission state transitions and DR surfacing fixes.

The guidance node reports every state change of Algorithm 3 with ``event = transition`` and
``from``, ``to``, ``reason``, ``target``, ``t_s``; a reason ``waypoint K reached`` marks the
waypoint it believed reached. The dead-reckoning node reports each surfacing fix with
``event = surfacing`` and ``dr_error_m`` (fix minus DR, as measured by the GPS) and ``t_s``.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from ..stamps import NS_PER_S
from ..topics import DEAD_RECKONING, GUIDANCE
from .series import DiagnosticEvent

DONE = 'DONE'
ABORTED = 'ABORTED'
ENDED = (DONE, ABORTED)     # terminal states: the glider no longer follows the path
PATH_REPLACED = 'path replaced'
_REACHED = re.compile(r'^waypoint (\d+) reached')


@dataclass(frozen=True)
class Transition:
    """One mission state change: t_s (s), from/to state names, reason, target after it."""

    t_s: float
    from_state: str
    to_state: str
    reason: str
    target: int


def _t_s(ev: DiagnosticEvent) -> float:
    try:
        return float(ev.values['t_s'])
    except (KeyError, ValueError):
        return ev.stamp_ns / NS_PER_S


def transitions(events: list[DiagnosticEvent], node: str = GUIDANCE) -> list[Transition]:
    """The mission transitions reported by ``node``, in time order (a path replacement is a
    Transition with empty states and the reason PATH_REPLACED)."""
    out = []
    for ev in events:
        if ev.name != node:
            continue
        if ev.values.get('event') == 'set_path':  # a marker: waypoint indices start again
            out.append(Transition(_t_s(ev), '', '', PATH_REPLACED, -1))
            continue
        if ev.values.get('event') != 'transition':
            continue
        try:
            target = int(ev.values.get('target', '-1'))
        except ValueError:
            target = -1
        out.append(Transition(_t_s(ev), ev.values.get('from', ''), ev.values.get('to', ''),
                              ev.values.get('reason', ''), target))
    return sorted(out, key=lambda tr: tr.t_s)


def state_at(t_s: np.ndarray, trs: list[Transition], initial: str = 'DIVING') -> np.ndarray:
    """Mission state name at each time (the state entered by the latest transition <= t)."""
    trs = [tr for tr in trs if tr.to_state]
    names = np.array([initial] + [tr.to_state for tr in trs], dtype=object)
    times = np.array([tr.t_s for tr in trs], dtype=float)
    return names[np.searchsorted(times, np.asarray(t_s, dtype=float), side='right')]


def waypoints_reached(trs: list[Transition]) -> list[tuple[float, int]]:
    """(time s, waypoint index) of each waypoint the guidance believed reached (first report)."""
    seen: set[int] = set()
    out = []
    for tr in trs:
        m = _REACHED.match(tr.reason)
        if m and int(m.group(1)) not in seen:
            seen.add(int(m.group(1)))
            out.append((tr.t_s, int(m.group(1))))
        if tr.reason == PATH_REPLACED:
            seen.clear()
    return out


def reported_surfacings(events: list[DiagnosticEvent], node: str = DEAD_RECKONING) -> list[tuple[float, float]]:
    """(time s, GPS-measured DR error m) of each surfacing fix the DR node reported."""
    out = []
    for ev in events:
        if ev.name == node and ev.values.get('event') == 'surfacing':
            try:
                out.append((_t_s(ev), float(ev.values['dr_error_m'])))
            except (KeyError, ValueError):
                continue
    return sorted(out)
