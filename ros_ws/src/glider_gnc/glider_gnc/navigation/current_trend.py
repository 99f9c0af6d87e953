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

from statistics import NormalDist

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
    samples; per vehicle the dead reckoning uses the trend once the dive samples reject a
    steady current, otherwise the constant model.

    The test (a fading-memory innovation chi-square test, as the manoeuvre detection of a
    variable-dimension filter, Bar-Shalom & Birmiwal 1982): under a steady current two
    consecutive dive samples differ only by what is new in each, the fix errors
    (2 fix_std^2 / T^2 per sample) and the observer error that changes from dive to dive
    (``auto_change_std_mps``); the slowly varying observer error (``velocity_error_std_mps``)
    is common to both and cancels. So per dive k >= 1

        nis_k = |s_k - s_(k-1)|^2 / (2 auto_change_std^2 + 2 fix_std^2 (1/T_k^2 + 1/T_(k-1)^2))

    is chi-square with 2 degrees of freedom. Their fading-memory sum eps = m eps + nis_k (m =
    ``auto_memory``), scaled to its effective degrees of freedom (Satterthwaite: 2 w1^2 / w2 of
    the weights), is compared with the chi-square quantile (Wilson-Hilferty) at
    1 - ``auto_false_alarm``: above it the current is changing and the trend (which needs two
    samples for a rate) predicts the next dive. (Consecutive differences share a sample, so
    the nis are not independent: with white sample noise the test rejects a steady current on
    ~2 % of the dives at a nominal 1 %.) The random walks of the two filters are not
    used for the choice: they are generous (a tide's change over one dive is within the
    constant filter's 1-sigma), so their likelihoods do not tell the two waters apart."""

    def __init__(self, n: int, prior_ne: np.ndarray | None, params: CurrentEstimatorParams) -> None:
        self.params = params
        self.constant = CurrentEstimator(n, prior_ne, params)
        self.trend = CurrentTrendEstimator(n, prior_ne, params)
        self.statistic = np.zeros(n)          # fading-memory sum of nis
        self._w1 = np.zeros(n)                # sum of the weights
        self._w2 = np.zeros(n)                # sum of the squared weights
        self._last_interval = np.full(n, np.nan)
        self._z = NormalDist().inv_cdf(1.0 - params.auto_false_alarm)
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

    def steady_rejected(self) -> np.ndarray:
        """(N,) bool: the dive samples so far reject a steady current at ``auto_false_alarm``."""
        seen = self._w1 > 0.0
        w1 = np.where(seen, self._w1, 1.0)
        dof = 2.0 * w1 ** 2 / np.where(seen, self._w2, 1.0)
        x = self.statistic / w1 * dof / 2.0
        quantile = dof * (1.0 - 2.0 / (9.0 * dof) + self._z * np.sqrt(2.0 / (9.0 * dof))) ** 3
        return seen & (x > quantile)

    def update(self, t: float, mask: np.ndarray, fix_displacement: np.ndarray,
               relative_displacement: np.ndarray, interval_s: np.ndarray) -> np.ndarray:
        """Test the new dive sample against the last one, then update both models."""
        p = self.params
        sample, ok, interval = self.constant.samples(mask, fix_displacement,
                                                     relative_displacement, interval_s)
        if ok.any():
            i = np.flatnonzero(ok)
            last = self.constant.last_sample[i]
            has_last = np.all(np.isfinite(last), axis=1) & np.isfinite(self._last_interval[i])
            t_last = np.where(has_last, self._last_interval[i], 1.0)
            var = 2.0 * (p.auto_change_std_mps ** 2 + p.fix_std_m ** 2 / interval[i] ** 2
                         + p.fix_std_m ** 2 / t_last ** 2)
            nis = np.sum((sample[i] - np.where(has_last[:, None], last, 0.0)) ** 2, axis=1) / var
            m = p.auto_memory
            self.statistic[i] = np.where(has_last, m * self.statistic[i] + nis, self.statistic[i])
            self._w1[i] = np.where(has_last, m * self._w1[i] + 1.0, self._w1[i])
            self._w2[i] = np.where(has_last, m * m * self._w2[i] + 1.0, self._w2[i])
            self._last_interval[i] = interval[i]
        self.constant.update(t, mask, fix_displacement, relative_displacement, interval_s)
        self.trend.update(t, mask, fix_displacement, relative_displacement, interval_s)
        self.use_trend = (self.trend.dives >= 2) & self.steady_rejected()
        return ok
