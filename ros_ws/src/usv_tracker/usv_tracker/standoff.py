"""Stand-off tracking (chapter 6, L1528-L1533): stay within acoustic range, do not intercept.

Instead of driving the range to zero, the USV keeps the estimated glider inside a circle of
radius R_s (``radius_m``, well inside the ~300 m acoustic range) and otherwise drifts with the
propellers stopped, which is what saves energy, and holds station while the glider spirals
(both drift with the same current). Per vessel a two-state machine with hysteresis:

- idle (drift) -> follow when the estimated range d exceeds R_s;
- follow -> idle when d falls below R_in = ``idle_ratio`` R_s (the glider came back, as in a
  spiral);
- following aims at the nearest point of the circle R_f = ``follow_ratio`` R_s around the
  target (0.95: just inside the circle, so taking up the follow costs no catch-up burst; with
  0.8 the 1 h straight case used 104 kJ instead of 100 kJ at R_s = 150 m): the CB law of
  eq. 5.2-5.3 is applied to P~_s = P~ (1 - R_f / d)^+, so a glider running straight is
  followed at distance R_f at its own speed (no burst-and-coast, the cheapest way to keep up
  given that propeller power grows with speed^1.5).
- a track whose position standard deviation exceeds ``lost_std_m`` (long dropouts) is closed
  in on (aim radius R_in / 2) until the fixes come back.

The range may breathe inside the circle, so following uses a gentler CB law than intercepting
(``cb``: smaller approach speed, longer transient Lambda) and the target velocity low-passed
with ``velocity_filter_time_s``: the USV then holds a steady speed instead of copying the speed
changes of the saw-tooth (dive/climb inflections) and of the estimate's noise.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .cb_guidance import CbParams


@dataclass(frozen=True)
class StandoffParams:
    """Stand-off geometry (m) and hysteresis ratios."""

    radius_m: float = 150.0
    follow_ratio: float = 0.95
    idle_ratio: float = 0.6
    lost_std_m: float = 25.0
    velocity_filter_time_s: float = 120.0
    cb: CbParams = field(default_factory=lambda: CbParams(approach_speed_mps=0.3, transient_m=40.0))

    def __post_init__(self) -> None:
        if not (math.isfinite(self.radius_m) and self.radius_m > 0.0):
            raise ValueError(f'StandoffParams.radius_m must be > 0, got {self.radius_m}')
        if not 0.0 < self.idle_ratio < self.follow_ratio < 1.0:
            raise ValueError('StandoffParams: need 0 < idle_ratio < follow_ratio < 1, got '
                             f'{self.idle_ratio}, {self.follow_ratio}')
        if not self.velocity_filter_time_s > 0.0:
            raise ValueError('StandoffParams.velocity_filter_time_s must be > 0, got '
                             f'{self.velocity_filter_time_s}')
        if not self.lost_std_m > 0.0:
            raise ValueError(f'StandoffParams.lost_std_m must be > 0, got {self.lost_std_m}')


class StandoffLogic:
    """The idle/follow state of N vessels."""

    def __init__(self, n: int, params: StandoffParams) -> None:
        self.params = params
        self.following = np.zeros(n, dtype=bool)

    def step(self, rel: np.ndarray, position_std_m: np.ndarray,
             has_track: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Update the state from the relative position target - USV (N, 2), the track's
        position std (N,) and whether there is a track (N,); returns (following (N,), the
        relative position to feed the CB law)."""
        p = self.params
        d = np.hypot(rel[:, 0], rel[:, 1])
        lost = position_std_m > p.lost_std_m
        new = np.where(self.following, d > p.idle_ratio * p.radius_m, d > p.radius_m) | lost
        self.following = np.where(has_track, new, self.following)
        aim = np.where(lost, 0.5 * p.idle_ratio * p.radius_m, p.follow_ratio * p.radius_m)
        scale = np.clip(1.0 - aim / np.maximum(d, 1e-9), 0.0, None)
        return self.following.copy(), rel * scale[:, None]
