"""Waypoint path following: the mission state machine + LOS/ILOS, the one object the guidance
node (N = 1) and the batch mission simulator (N gliders) call at the guidance rate."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .los import LineOfSight, LosParams
from .mission import Mission, MissionParams, MissionState, Transition, submerged
from .path import track_errors


@dataclass(frozen=True)
class GuidanceOutput:
    """References and path errors of N gliders at one guidance step.

    heading_ned: LOS/ILOS heading reference psi_d (rad, NED compass, eq. 4.6/4.8).
    pitch_abs_rad: glide pitch magnitude (rad); the autopilot signs it for dive/climb.
    depth_min_m, depth_max_m: depth band of the dive/climb cycles (m).
    surface: True = climb to / stay at the surface, False = dive/climb cycles.
    along_m, cross_m: x_e and y_e of eq. 4.4 on the active leg (m; y_e > 0 right of the path).
    target: index of the waypoint the active leg leads to; state: MissionState values.
    """

    heading_ned: np.ndarray
    pitch_abs_rad: np.ndarray
    depth_min_m: np.ndarray
    depth_max_m: np.ndarray
    surface: np.ndarray
    along_m: np.ndarray
    cross_m: np.ndarray
    target: np.ndarray
    state: np.ndarray
    transitions: list[Transition]


class WaypointGuidance:
    """Algorithm 3 guidance of N gliders with waypoints ``(M, 2)`` or ``(N, M, 2)`` (NED m)."""

    def __init__(self, los: LosParams, mission: MissionParams, waypoints: np.ndarray,
                 n: int = 1) -> None:
        self.n = int(n)
        self.los = LineOfSight(los, self.n)
        self.mission = Mission(mission, waypoints, self.n)
        self._last_t: float | None = None

    @property
    def waypoints(self) -> np.ndarray:
        """The active waypoint lists (N, M, 2), NED metres."""
        return self.mission.waypoints

    def set_waypoints(self, waypoints: np.ndarray) -> None:
        """Replace the path while running (restarts at the first leg, clears the integral)."""
        self.mission.set_waypoints(waypoints)
        self.los.reset()

    def abort(self, t_s: float, mask: np.ndarray, reason: str) -> list[Transition]:
        """The autopilot aborted these gliders (N,) to the surface: their missions end
        (MissionState.ABORTED, surface requested from then on); returns the transitions."""
        return self.mission.abort(t_s, mask, reason)

    def step(self, t_s: float, nav_ne: np.ndarray, nav_depth_m: np.ndarray,
             gps_fix: np.ndarray) -> GuidanceOutput:
        """One guidance step at sim time t_s (s) from the navigation estimate (north/east
        (N, 2), depth (N,), m) and the GPS fix flags (N,)."""
        nav_ne = np.asarray(nav_ne, dtype=float).reshape(self.n, 2)
        dt = 0.0 if self._last_t is None else t_s - self._last_t
        if dt < 0.0:
            raise ValueError(f'guidance time went back from {self._last_t} s to {t_s} s')
        self._last_t = t_s
        events = self.mission.update(t_s, nav_ne, nav_depth_m, gps_fix)
        self.los.reset(self.mission.leg_changed)
        p_from, _, xi = self.mission.leg()
        x_e, y_e = track_errors(nav_ne, p_from, xi)
        heading = self.los.heading(xi, y_e)
        # the integral runs only while gliding: drifting at the surface is no path error
        self.los.advance(dt, y_e, submerged(self.mission.state))
        mp = self.mission.params
        n = self.n
        return GuidanceOutput(
            heading_ned=heading, pitch_abs_rad=np.full(n, np.radians(mp.pitch_abs_deg)),
            depth_min_m=np.full(n, mp.depth_min_m), depth_max_m=np.full(n, mp.depth_max_m),
            surface=self.mission.surface_requested(), along_m=x_e, cross_m=y_e,
            target=self.mission.target.copy(), state=self.mission.state.copy(), transitions=events)

    def state_names(self) -> list[str]:
        """Mission state of every glider by name."""
        return [MissionState(s).name for s in self.mission.state]
