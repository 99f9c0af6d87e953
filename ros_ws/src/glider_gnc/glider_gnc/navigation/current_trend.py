"""Depth-averaged current with its rate of change: the dive samples extrapolated (tides).

The constant model holds the last dive's current through the next dive, which in a tide is
one dive stale (an M2 ellipse turns ~12 deg per 25 min). Here each axis is a constant-velocity
Kalman filter over the dive samples: state (c, c_dot) at the reference time t_ref, with

    predict over D = t - t_ref:  F = [[1, D], [0, 1]],
                                 Q = q_c [[D, 0], [0, 0]] + q_r [[D^3/3, D^2/2], [D^2/2, D]]
    measure a dive [t0, t1]:     z = c((t0 + t1) / 2) + v,  var(v) = r (as the constant model)

(the average of a linearly changing current over the dive is its value at mid-dive). The dead
reckoning uses c(t) = c + c_dot (t - t_ref) at every step. Both axes share the covariance (the
model and the samples are isotropic), per vehicle. Before the first dive the estimate is the
prior with c_dot = 0; the rate needs two dives to show.
"""
from __future__ import annotations

import numpy as np

from .current_estimation import CurrentEstimator, CurrentEstimatorParams

_S_PER_H = 3600.0


class CurrentTrendEstimator(CurrentEstimator):
    """``estimate`` (N, 2) m/s at ``t_ref`` (N,) s, ``rate`` (N, 2) m/s^2, covariance ``cov``
    (N, 2, 2) of (c, c_dot) per axis; ``at(t)`` the extrapolated current."""

    def __init__(self, n: int, prior_ne: np.ndarray | None = None,
                 params: CurrentEstimatorParams = CurrentEstimatorParams(model='trend')) -> None:
        super().__init__(n, prior_ne, params)
        self.rate = np.zeros((n, 2))
        rate_std = params.trend_prior_mps_per_h / _S_PER_H
        self.cov = np.zeros((n, 2, 2))
        self.cov[:, 0, 0] = params.prior_std_mps ** 2
        self.cov[:, 1, 1] = rate_std ** 2
        self.t_ref = np.full(n, np.nan)
        self._q_rate = (params.trend_random_walk_mps_per_h_per_sqrt_h / _S_PER_H) ** 2 / _S_PER_H

    def _age(self, t: float) -> np.ndarray:
        return np.where(np.isfinite(self.t_ref), t - self.t_ref, 0.0)

    def at(self, t: float) -> np.ndarray:
        """c(t) = c + c_dot (t - t_ref) (N, 2) m/s (the prior before the first dive)."""
        return self.estimate + self.rate * self._age(t)[:, None]

    def predict_rows(self, i: np.ndarray, t_mid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(propagation time d (M,) s, predicted current (M, 2) m/s) of rows i at times t_mid
        (d = 0 for a row not updated yet: its prior)."""
        d = np.where(np.isfinite(self.t_ref[i]), t_mid - self.t_ref[i], 0.0)
        return d, self.estimate[i] + self.rate[i] * d[:, None]

    def _predicted_cov(self, p: np.ndarray, d: np.ndarray) -> np.ndarray:
        """Covariance (M, 2, 2) of (c, c_dot) rows ``p`` propagated over d (M,) s."""
        q_c, q_r = self.params.process_noise, self._q_rate
        d = np.maximum(d, 0.0)
        out = np.empty_like(p)
        out[:, 0, 0] = (p[:, 0, 0] + 2.0 * d * p[:, 0, 1] + d * d * p[:, 1, 1] + q_c * d
                        + q_r * d ** 3 / 3.0)
        out[:, 0, 1] = out[:, 1, 0] = p[:, 0, 1] + d * p[:, 1, 1] + q_r * d * d / 2.0
        out[:, 1, 1] = p[:, 1, 1] + q_r * d
        return out

    def variance_at(self, t: float) -> np.ndarray:
        """Variance (m/s)^2 per axis of c(t)."""
        return self._predicted_cov(self.cov, self._age(t))[:, 0, 0]

    def update(self, t: float, mask: np.ndarray, fix_displacement: np.ndarray,
               relative_displacement: np.ndarray, interval_s: np.ndarray) -> np.ndarray:
        """Fuse one dive (see ``CurrentEstimator.update``) as a sample at mid-dive."""
        sample, ok, interval = self.samples(mask, fix_displacement, relative_displacement,
                                            interval_s)
        if not ok.any():
            return ok
        i = np.flatnonzero(ok)
        t_mid = t - 0.5 * interval[i]
        d, c_pred = self.predict_rows(i, t_mid)
        cov = self._predicted_cov(self.cov[i], d)
        s = cov[:, 0, 0] + self.sample_variance(interval[i])
        k_c, k_r = cov[:, 0, 0] / s, cov[:, 1, 0] / s
        innovation = sample[i] - c_pred
        self.estimate[i] = c_pred + k_c[:, None] * innovation
        self.rate[i] = self.rate[i] + k_r[:, None] * innovation
        # (I - K H) P with H = [1, 0]
        new = np.empty_like(cov)
        new[:, 0, 0] = (1.0 - k_c) * cov[:, 0, 0]
        new[:, 0, 1] = new[:, 1, 0] = (1.0 - k_c) * cov[:, 0, 1]
        new[:, 1, 1] = cov[:, 1, 1] - k_r * cov[:, 0, 1]
        self.cov[i] = new
        self.variance[i] = new[:, 0, 0]
        self.t_ref[i] = t_mid
        self.t_last[i] = t
        self.dives[i] += 1
        self.last_sample[i] = sample[i]
        return ok


class CurrentModelSelector:
    """``model = 'auto'``: the constant and the trend estimator side by side on the same dive
    samples; per vehicle the dead reckoning uses the one whose predictions of the recent dive
    samples were better (an exponentially weighted mean of the squared prediction error, weight
    ``SCORE_MEMORY`` on the past). The trend is only chosen once it has seen three dives (the
    rate needs two to show, the third to be tested)."""

    SCORE_MEMORY = 0.5

    def __init__(self, n: int, prior_ne: np.ndarray | None, params: CurrentEstimatorParams) -> None:
        self.params = params
        self.constant = CurrentEstimator(n, prior_ne, params)
        self.trend = CurrentTrendEstimator(n, prior_ne, params)
        self.score = np.zeros((n, 2))          # [constant, trend], (m/s)^2
        self.use_trend = np.zeros(n, dtype=bool)

    @property
    def estimate(self) -> np.ndarray:
        return np.where(self.use_trend[:, None], self.trend.estimate, self.constant.estimate)

    @property
    def dives(self) -> np.ndarray:
        return self.constant.dives

    def at(self, t: float) -> np.ndarray:
        """The chosen model's current (N, 2) m/s at time t (s)."""
        return np.where(self.use_trend[:, None], self.trend.at(t), self.constant.at(t))

    def variance_at(self, t: float) -> np.ndarray:
        return np.where(self.use_trend, self.trend.variance_at(t), self.constant.variance_at(t))

    def update(self, t: float, mask: np.ndarray, fix_displacement: np.ndarray,
               relative_displacement: np.ndarray, interval_s: np.ndarray) -> np.ndarray:
        """Score both models on the new dive sample (their predictions for mid-dive, before
        learning from it), then update both."""
        sample, ok, interval = self.constant.samples(mask, fix_displacement,
                                                     relative_displacement, interval_s)
        if ok.any():
            i = np.flatnonzero(ok)
            c_pred = self.constant.estimate[i]
            _, t_pred = self.trend.predict_rows(i, t - 0.5 * interval[i])
            err = np.column_stack([np.sum((sample[i] - c_pred) ** 2, axis=1),
                                   np.sum((sample[i] - t_pred) ** 2, axis=1)])
            first = self.constant.dives[i] == 0
            a = self.SCORE_MEMORY
            self.score[i] = np.where(first[:, None], 0.0, a * self.score[i] + (1.0 - a) * err)
        self.constant.update(t, mask, fix_displacement, relative_displacement, interval_s)
        self.trend.update(t, mask, fix_displacement, relative_displacement, interval_s)
        self.use_trend = (self.trend.dives >= 3) & (self.score[:, 1] < self.score[:, 0])
        return ok
