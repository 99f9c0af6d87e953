"""Depth-averaged current from the dead-reckoning drift between two GPS fixes (batch).

Between the last fix before a dive (t0, p0) and the first fix after it (t1, p1), the water-
relative dead reckoning moves the glider by d_rel (no current in it). What the fixes show beyond
that is the water's displacement, so one dive measures the current averaged over the dive:

    c_dive = (p1 - p0 - d_rel) / (t1 - t0)          (m/s, NED north/east)

The estimate is a Kalman filter over dives with a random-walk current model, per vehicle and
isotropic: predict var += q (t - t_last), measurement variance r = velocity_error_std^2 +
2 fix_std^2 / T^2 (the observer's speed error does not average out over a dive; the two fix
errors do). The first dive uses the prior (zero or a configured value) with ``prior_std``.
The simulator's current is never an input: only fixes and the relative dead reckoning.

``model = 'trend'`` (``glider_gnc.navigation.current_trend``) also estimates the current's rate
of change, so the dead reckoning extrapolates it through the next dive (tidal waters).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


CURRENT_MODELS = ('constant', 'trend', 'auto')


@dataclass(frozen=True)
class CurrentEstimatorParams:
    """prior_std_mps: 1-sigma uncertainty of the prior current (m/s, per axis);
    random_walk_mps_per_sqrt_h: how fast the depth-averaged current may change
    (m/s per sqrt(hour)); velocity_error_std_mps: slowly varying error of the relative-velocity
    observer (m/s); fix_std_m: GPS horizontal error (m, per axis); min_interval_s: shorter fix
    gaps are not dives and give no current sample (s); max_current_mps: larger samples are
    rejected as outliers (m/s).

    model: 'constant' (the current is held over a dive), 'trend' (current and its rate of
    change, extrapolated; ``current_trend``) or 'auto' (both; per vehicle the trend once the
    dive samples reject a steady current, ``current_trend.CurrentModelSelector``);
    trend_prior_mps_per_h: 1-sigma prior of the rate (m/s per hour; an M2 tide of amplitude A
    turns at up to 0.51 A per hour); trend_random_walk_mps_per_h_per_sqrt_h: how fast the rate
    itself may change (m/s per hour per sqrt(hour)).

    'auto' only: auto_change_std_mps: 1-sigma per axis of the part of a dive sample's error
    that is new from one dive to the next (m/s; the slowly varying velocity_error_std_mps is
    common to consecutive dives; ``default_params``: the velocity observer's test RMSE);
    auto_false_alarm: probability that the steady-current test rejects a steady current
    (dimensionless, per test); auto_memory: weight of the past dives in the test's fading
    memory (dimensionless per dive, 0 = the last dive alone)."""

    prior_std_mps: float = 0.3
    random_walk_mps_per_sqrt_h: float = 0.05
    velocity_error_std_mps: float = 0.02
    fix_std_m: float = 5.0
    min_interval_s: float = 120.0
    max_current_mps: float = 1.5
    model: str = 'constant'
    trend_prior_mps_per_h: float = 0.1
    trend_random_walk_mps_per_h_per_sqrt_h: float = 0.2
    auto_change_std_mps: float = 0.003
    auto_false_alarm: float = 0.01
    auto_memory: float = 0.5

    def __post_init__(self) -> None:
        if self.model not in CURRENT_MODELS:
            raise ValueError(f'CurrentEstimatorParams.model: {self.model!r} is not one of '
                             f'{CURRENT_MODELS}')
        if not (self.trend_prior_mps_per_h >= 0.0 and self.trend_random_walk_mps_per_h_per_sqrt_h >= 0.0):
            raise ValueError('CurrentEstimatorParams: the trend prior and random walk must be >= 0')
        if not (self.auto_change_std_mps >= 0.0 and 0.0 < self.auto_false_alarm < 0.5
                and 0.0 <= self.auto_memory < 1.0):
            raise ValueError('CurrentEstimatorParams: auto_change_std_mps must be >= 0, '
                             'auto_false_alarm in (0, 0.5), auto_memory in [0, 1)')
        for name in ('prior_std_mps', 'velocity_error_std_mps', 'fix_std_m', 'max_current_mps'):
            if not getattr(self, name) > 0.0:
                raise ValueError(f'CurrentEstimatorParams.{name} must be > 0')
        if self.random_walk_mps_per_sqrt_h < 0.0 or self.min_interval_s < 0.0:
            raise ValueError('CurrentEstimatorParams: random walk and min interval must be >= 0')

    @property
    def process_noise(self) -> float:
        """q of the random walk, (m/s)^2 per second."""
        return self.random_walk_mps_per_sqrt_h ** 2 / 3600.0


class CurrentEstimator:
    """Depth-averaged current estimate of N vehicles: ``estimate`` (N, 2) m/s and ``variance`` (N,)."""

    def __init__(self, n: int, prior_ne: np.ndarray | None = None,
                 params: CurrentEstimatorParams = CurrentEstimatorParams()) -> None:
        self.params = params
        prior = np.zeros((n, 2)) if prior_ne is None else np.broadcast_to(
            np.asarray(prior_ne, dtype=float), (n, 2)).copy()
        if not np.all(np.isfinite(prior)):
            raise ValueError('CurrentEstimator: the prior current must be finite')
        self.estimate = prior
        self.variance = np.full(n, params.prior_std_mps ** 2)
        self.t_last = np.full(n, np.nan)
        self.dives = np.zeros(n, dtype=int)
        self.last_sample = np.full((n, 2), np.nan)

    def at(self, t: float) -> np.ndarray:
        """The current (N, 2) m/s the dead reckoning uses at time t (s): the estimate."""
        return self.estimate

    def variance_at(self, t: float) -> np.ndarray:
        """Variance (m/s)^2 per axis of the estimate propagated to time t (s)."""
        age = np.where(np.isfinite(self.t_last), t - self.t_last, 0.0)
        return self.variance + self.params.process_noise * np.maximum(age, 0.0)

    def samples(self, mask: np.ndarray, fix_displacement: np.ndarray,
                relative_displacement: np.ndarray, interval_s: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(dive-averaged current samples (N, 2) m/s, usable (N,), interval (N,) s): a long
        enough dive and a plausible sample."""
        p = self.params
        mask = np.asarray(mask, dtype=bool)
        interval = np.asarray(interval_s, dtype=float)
        with np.errstate(invalid='ignore', divide='ignore'):
            sample = (np.asarray(fix_displacement) - np.asarray(relative_displacement)) / interval[:, None]
        ok = mask & (interval >= max(p.min_interval_s, 1e-9)) & np.all(np.isfinite(sample), axis=1)
        ok &= np.linalg.norm(np.where(np.isfinite(sample), sample, 0.0), axis=1) <= p.max_current_mps
        return sample, ok, interval

    def sample_variance(self, interval_s: np.ndarray) -> np.ndarray:
        """Measurement variance (m/s)^2 of a dive sample over ``interval_s`` (s)."""
        p = self.params
        return p.velocity_error_std_mps ** 2 + 2.0 * p.fix_std_m ** 2 / interval_s ** 2

    def update(self, t: float, mask: np.ndarray, fix_displacement: np.ndarray,
               relative_displacement: np.ndarray, interval_s: np.ndarray) -> np.ndarray:
        """Fuse one dive where ``mask``: displacements (N, 2) m between the fixes, interval (N,) s.

        Returns a bool array of the vehicles whose estimate was updated (long enough dive and
        a plausible sample).
        """
        sample, ok, interval = self.samples(mask, fix_displacement, relative_displacement,
                                            interval_s)
        if not ok.any():
            return ok
        var_pred = self.variance_at(t)[ok]
        r = self.sample_variance(interval[ok])
        gain = var_pred / (var_pred + r)
        self.estimate[ok] += gain[:, None] * (sample[ok] - self.estimate[ok])
        self.variance[ok] = (1.0 - gain) * var_pred
        self.t_last[ok] = t
        self.dives[ok] += 1
        self.last_sample[ok] = sample[ok]
        return ok


def current_estimator(n: int, prior_ne: np.ndarray | None = None,
                      params: CurrentEstimatorParams = CurrentEstimatorParams()) -> CurrentEstimator:
    """The estimator of ``params.model`` for N vehicles."""
    if params.model == 'trend':
        from .current_trend import CurrentTrendEstimator
        return CurrentTrendEstimator(n, prior_ne, params)
    if params.model == 'auto':
        from .current_trend import CurrentModelSelector
        return CurrentModelSelector(n, prior_ne, params)
    return CurrentEstimator(n, prior_ne, params)
