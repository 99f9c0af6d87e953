"""The waypoint mission state machine of Algorithm 3 (thesis L1062), batch over N gliders.

A glider follows leg k (waypoint k-1 -> waypoint k, the "target") in dive/climb cycles inside
the depth band; the autopilot's buoyancy engine does the cycling, the mission only says
"cycle" or "surface". When the navigation believes the target is reached (circle of acceptance,
eq. 4.10, or the along-track distance has passed the target), the target advances and the
glider surfaces for a GPS fix; it also surfaces, keeping its target, after a maximum time or
distance submerged. At the surface it waits for a fix, lets the navigation re-initialise from
it for ``fix_settle_s`` and dives towards the next leg. After the last waypoint it stays at
the surface (DONE).

    DIVING --reached/limit--> SURFACING --depth <= surface_depth--> AWAITING_FIX
    SURFACING/AWAITING_FIX --GPS fix--> REINIT --settled--> DIVING (or DONE after the last)
    AWAITING_FIX --no fix within fix_timeout_s--> DIVING (or DONE)
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from .path import inside_acceptance, leg_lengths, path_tangential_angle, track_errors, \
    validate_waypoints


class MissionState(IntEnum):
    """States of the mission (published by name on /diagnostics)."""

    DIVING = 0        # dive/climb cycles along the active leg
    SURFACING = 1     # climbing to the surface for a GPS fix
    AWAITING_FIX = 2  # at the surface, no fix yet
    REINIT = 3        # fix received, navigation re-initialising
    DONE = 4          # last waypoint reached, holding at the surface
    ABORTED = 5       # the autopilot aborted the mission to the surface: no more dives (terminal)


SUBMERGED_STATES = (MissionState.DIVING, MissionState.SURFACING)
# plain ints for the array comparisons of the hot path
_DIVING, _SURFACING, _AWAITING_FIX, _REINIT, _DONE, _ABORTED = (int(s) for s in MissionState)


def submerged(state: np.ndarray) -> np.ndarray:
    """True where the state is one of SUBMERGED_STATES (gliding along the path)."""
    return np.asarray(state) <= _SURFACING


@dataclass(frozen=True)
class MissionParams:
    """Parameters of the mission state machine.

    acceptance_radius_m: R_{k+1} of the circle of acceptance, eq. 4.10 (m).
    pass_waypoint: also accept the target when the along-track distance x_e (eq. 4.4) exceeds
      the leg length, so a glider whose estimate misses the circle still surfaces.
    depth_min_m, depth_max_m: depth band of the dive/climb cycles (m, 0 <= min < max).
    pitch_abs_deg: magnitude of the glide pitch reference (deg; 20-30 deg is optimal, L657).
    surface_depth_m: estimated depth (m) at or above which the glider counts as surfaced.
    fix_settle_s: time (s) after the first GPS fix of a surfacing before diving again.
    fix_timeout_s: dive on without a fix after this long at the surface (s, 0 = wait forever).
    max_submerged_s, max_submerged_distance_m: surface for a fix after this long or this far
      (estimated) on a dive, keeping the target (0 = no limit).
    first_dive_max_s: limit of the first dive (s, 0 = as the others): a short test dive from
      which the navigation learns the depth-averaged current before the long dives.
    dive_growth: with first_dive_max_s, dive k is limited to first_dive_max_s * growth^(k-1),
      at most max_submerged_s (1 = only the first dive is short): the dives lengthen as the
      navigation's current estimate improves.
    start_with_fix: a glider that starts at the surface waits for a GPS fix (and the
      navigation's re-initialisation) before its first dive, as Algorithm 3 requires.
    """

    acceptance_radius_m: float = 25.0
    pass_waypoint: bool = True
    depth_min_m: float = 5.0
    depth_max_m: float = 60.0
    pitch_abs_deg: float = 25.0
    surface_depth_m: float = 1.0
    fix_settle_s: float = 5.0
    fix_timeout_s: float = 900.0
    max_submerged_s: float = 0.0
    max_submerged_distance_m: float = 0.0
    first_dive_max_s: float = 0.0
    dive_growth: float = 1.0
    start_with_fix: bool = True

    def __post_init__(self) -> None:
        for name in ('acceptance_radius_m', 'depth_max_m', 'pitch_abs_deg'):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0.0):
                raise ValueError(f'{name}: {v} must be a positive number')
        for name in ('depth_min_m', 'surface_depth_m', 'fix_settle_s', 'fix_timeout_s',
                     'max_submerged_s', 'max_submerged_distance_m', 'first_dive_max_s'):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0.0):
                raise ValueError(f'{name}: {v} must be a non-negative number')
        if not (np.isfinite(self.dive_growth) and self.dive_growth >= 1.0):
            raise ValueError(f'dive_growth: {self.dive_growth} must be a number >= 1')
        if not self.depth_min_m < self.depth_max_m:
            raise ValueError(f'depth_min_m: {self.depth_min_m} must be below depth_max_m '
                             f'{self.depth_max_m}')
        if self.pitch_abs_deg >= 45.0:
            raise ValueError(f'pitch_abs_deg: {self.pitch_abs_deg} must be below 45 deg (eq. 4.9)')


@dataclass(frozen=True)
class Transition:
    """One state change of one glider: when, from/to, the target waypoint after it, why."""

    vehicle: int
    t_s: float
    from_state: MissionState
    to_state: MissionState
    target: int
    reason: str


class Mission:
    """Algorithm 3 for N gliders sharing one waypoint list ``(M, 2)`` or with their own
    ``(N, M, 2)`` (NED north/east metres)."""

    def __init__(self, params: MissionParams, waypoints: np.ndarray, n: int = 1) -> None:
        self.params = params
        self.n = int(n)
        self.state = np.full(self.n, int(MissionState.DIVING))
        self.set_waypoints(waypoints)
        self.entered_s = np.zeros(self.n)           # time the current state began
        self.dive_start_s = np.zeros(self.n)
        self.dive_distance_m = np.zeros(self.n)     # estimated path length of this dive
        self.first_fix_s = np.full(self.n, np.nan)
        self.surfacings = np.zeros(self.n, dtype=int)
        self.dives = np.zeros(self.n, dtype=int)       # dives started (the first is dive 1)
        self._last_ne: np.ndarray | None = None
        self._started = False

    # --- waypoints ------------------------------------------------------------------------
    def set_waypoints(self, waypoints: np.ndarray) -> None:
        """Replace the path: every glider restarts at leg 1 (waypoint 0 -> 1); a glider that
        had finished dives again, the others keep their state (a surfaced one dives after its
        fix; an aborted one stays aborted)."""
        w = validate_waypoints(waypoints)
        self.waypoints = np.broadcast_to(w, (self.n,) + w.shape[-2:]).copy()
        self.lengths = leg_lengths(self.waypoints)
        self.target = np.ones(self.n, dtype=int)
        self.finished = np.zeros(self.n, dtype=bool)
        self.leg_changed = np.ones(self.n, dtype=bool)
        done = self.state == MissionState.DONE
        self.state[done] = int(MissionState.DIVING)

    @property
    def n_waypoints(self) -> int:
        return self.waypoints.shape[1]

    def leg(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(start point (N, 2), target point (N, 2), path angle xi_p (N,)) of the active legs."""
        rows = np.arange(self.n)
        p_from = self.waypoints[rows, self.target - 1]
        p_to = self.waypoints[rows, self.target]
        return p_from, p_to, path_tangential_angle(p_from, p_to)

    # --- the state machine --------------------------------------------------------------
    def update(self, t_s: float, nav_ne: np.ndarray, nav_depth_m: np.ndarray,
               gps_fix: np.ndarray) -> list[Transition]:
        """Advance every glider's state with its navigation estimate (north/east (N, 2), depth
        (N,), m) and whether a valid GPS fix is in (N,); returns the transitions of this step."""
        p = self.params
        nav_ne = np.asarray(nav_ne, dtype=float).reshape(self.n, 2)
        depth = np.asarray(nav_depth_m, dtype=float).reshape(self.n)
        fix = np.asarray(gps_fix, dtype=bool).reshape(self.n)
        self.leg_changed = np.zeros(self.n, dtype=bool)
        events: list[Transition] = []
        S = MissionState
        st = self.state
        if not self._started:
            self._started = True
            if p.start_with_fix:
                up = depth <= p.surface_depth_m
                st[up] = _AWAITING_FIX
                for i in np.flatnonzero(up):
                    events.append(Transition(int(i), t_s, S.DIVING, S.AWAITING_FIX,
                                             int(self.target[i]), 'start at the surface'))
            self.dives[st == _DIVING] = 1

        diving = st == _DIVING
        if self._last_ne is not None:
            self.dive_distance_m += np.where(diving, np.linalg.norm(nav_ne - self._last_ne, axis=1),
                                             0.0)
        self._last_ne = nav_ne.copy()

        # waypoint reached (judged on the navigation estimate), while submerged
        submerged = (st <= _SURFACING) & ~self.finished
        p_from, p_to, xi = self.leg()
        x_e, _ = track_errors(nav_ne, p_from, xi)
        reached = submerged & inside_acceptance(nav_ne, p_to, p.acceptance_radius_m)
        if p.pass_waypoint:
            reached |= submerged & (x_e >= self.lengths[np.arange(self.n), self.target - 1])
        last = self.target >= self.n_waypoints - 1
        self.finished |= reached & last
        advance = reached & ~last
        reached_index = self.target.copy()
        self.target = self.target + advance
        self.leg_changed = advance.copy()
        for i in np.flatnonzero(reached & ~diving):
            events.append(Transition(int(i), t_s, S(st[i]), S(st[i]), int(self.target[i]),
                                     f'waypoint {reached_index[i]} reached'))

        moved = np.zeros(self.n, dtype=bool)   # gliders that changed state in this step

        def go(mask: np.ndarray, to: int, reason) -> None:
            mask = mask & ~moved
            if not mask.any():
                return
            for i in np.flatnonzero(mask):
                why = reason(i) if callable(reason) else reason
                events.append(Transition(int(i), t_s, S(st[i]), S(to), int(self.target[i]), why))
            st[mask] = to
            self.entered_s[mask] = t_s
            moved[mask] = True

        # DIVING -> SURFACING: target reached, or a limit of the dive
        go(diving & reached, _SURFACING, lambda i: f'waypoint {reached_index[i]} reached')
        limit_s = self.dive_limit_s()
        go(diving & (limit_s > 0.0) & (t_s - self.dive_start_s >= limit_s), _SURFACING,
           lambda i: f'{limit_s[i]:g} s submerged')
        if p.max_submerged_distance_m > 0.0:
            go(diving & (self.dive_distance_m >= p.max_submerged_distance_m), _SURFACING,
               f'{p.max_submerged_distance_m:g} m submerged')
        self.surfacings += diving & moved

        # SURFACING / AWAITING_FIX -> REINIT on a fix; SURFACING -> AWAITING_FIX at the surface
        waiting = ((st == _SURFACING) | (st == _AWAITING_FIX)) & ~moved
        self.first_fix_s[waiting & fix] = t_s
        go(waiting & fix, _REINIT, 'GPS fix')
        go((st == _SURFACING) & (depth <= p.surface_depth_m), _AWAITING_FIX, 'at the surface')
        if p.fix_timeout_s > 0.0:
            timeout = (st == _AWAITING_FIX) & (t_s - self.entered_s >= p.fix_timeout_s) & ~moved
            why = f'no GPS fix within {p.fix_timeout_s:g} s'
            go(timeout & self.finished, _DONE, why + ', mission end')
            go(timeout & ~self.finished, _DIVING, why)

        # REINIT -> DIVING / DONE once the navigation has settled on the fixes
        settled = (st == _REINIT) & fix & (t_s - self.first_fix_s >= p.fix_settle_s) & ~moved
        go(settled & self.finished, _DONE, 'last waypoint reached')
        go(settled & ~self.finished, _DIVING,
           lambda i: f'navigation re-initialised, diving to waypoint {self.target[i]}')

        new_dive = moved & (st == _DIVING)
        self.dive_start_s[new_dive] = t_s
        self.dive_distance_m[new_dive] = 0.0
        self.dives += new_dive
        return events

    def abort(self, t_s: float, mask: np.ndarray, reason: str) -> list[Transition]:
        """End the mission of the gliders in ``mask`` (N,): the autopilot latched an abort to
        the surface (a lost sensor), so no state of Algorithm 3 applies any more. ABORTED is
        terminal: ``update`` and a new path leave it. Returns the transitions."""
        mask = np.asarray(mask, dtype=bool).reshape(self.n) & (self.state != _ABORTED)
        events = [Transition(int(i), t_s, MissionState(int(self.state[i])), MissionState.ABORTED,
                             int(self.target[i]), reason) for i in np.flatnonzero(mask)]
        self.state[mask] = _ABORTED
        self.entered_s[mask] = t_s
        return events

    def dive_limit_s(self) -> np.ndarray:
        """Time limit (s, 0 = none) of every glider's present dive: first_dive_max_s for the
        first, then first_dive_max_s * dive_growth^(k-1) capped at max_submerged_s (or
        max_submerged_s itself when dive_growth is 1)."""
        p = self.params
        if p.first_dive_max_s <= 0.0:
            return np.full(self.n, p.max_submerged_s)
        later = np.maximum(self.dives, 1) - 1          # dives after the first
        if p.dive_growth > 1.0:
            limit = p.first_dive_max_s * p.dive_growth ** later.astype(float)
            if p.max_submerged_s > 0.0:
                limit = np.minimum(limit, p.max_submerged_s)
        else:
            limit = np.full(self.n, p.max_submerged_s)
        return np.where(later == 0, p.first_dive_max_s, limit)

    def surface_requested(self) -> np.ndarray:
        """True where the glider must be at (or climb to) the surface (N,)."""
        return self.state != _DIVING
