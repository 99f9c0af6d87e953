"""The dead-reckoning estimator of N gliders: observers, integration, fixes and current (batch).

One ``step`` per IMU sample (10 Hz in the node graph). Every ``observer_period_s`` the depth
filter takes the pressure depth, the feature front-end closes its averaging window and the
velocity observer updates (Slocum: Algorithm 1; rnn: Algorithm 2; oracle: the true relative
velocity). Every step integrates eq. 3.3 with the held observer estimate rotated by the latest
attitude, plus the depth-averaged current estimate. A new GPS fix sets the position (while
floating the position follows the fixes); a fix after a gap of at least ``dive_gap_s`` is a
surfacing: the DR error is recorded and the current estimator learns from the dive.

Inputs are measurements in the maths frames: AHRS Euler (phi, theta, psi) rad, gyro rad/s and
specific force m/s^2 in FRD, depth m (from pressure), actuator positions (r_x m, gamma rad, m_b
kg), GPS fix as local NED north/east m (NaN where there is no new fix this step). The oracle
also needs the true relative velocity (FRD); nothing else from the simulator is ever used.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .current_estimation import CurrentEstimatorParams, current_estimator
from .depth_rate import DepthRateFilter, DepthRateParams
from .features import ObserverFeatures
from .integration import body_velocity_from_ned
from .lstm_model import VelocityObserverModel
from .observers import LstmObserver, OracleObserver, SlocumObserver
from .slocum import SlocumParams

METHODS = ('rnn', 'slocum', 'oracle')


@dataclass(frozen=True)
class DeadReckoningParams:
    """method: rnn | slocum | oracle. step_period_s: period of ``step`` (s, the IMU's).
    observer_period_s: sample period of slocum/oracle (s; rnn uses its model's). surface_depth_m:
    shallower than this the glider floats and its velocity through the water is taken as 0.
    dive_gap_s: a fix after this long without one ends a dive (s). initial_std_m: position
    uncertainty before the first fix (m). fix_std_m: GPS horizontal error (m, per axis).
    velocity_error_std_mps: observer error used for the covariance growth (m/s, per axis; the
    position std grows as sqrt(fix^2 + (sigma_v^2 + var_current) t^2) while submerged).
    estimate_current: False keeps the prior current for ever (to show what the estimation buys)."""

    method: str = 'rnn'
    step_period_s: float = 0.1
    observer_period_s: float = 0.5
    surface_depth_m: float = 0.5
    dive_gap_s: float = 30.0
    initial_std_m: float = 10.0
    fix_std_m: float = 3.0
    velocity_error_std_mps: float = 0.03
    estimate_current: bool = True
    depth_rate: DepthRateParams = field(default_factory=DepthRateParams)
    slocum: SlocumParams = field(default_factory=SlocumParams)
    current: CurrentEstimatorParams = field(default_factory=CurrentEstimatorParams)

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f'dead-reckoning method {self.method!r} is not one of {METHODS}')
        if not self.step_period_s > 0.0:
            raise ValueError('DeadReckoningParams.step_period_s must be > 0')
        for name in ('dive_gap_s', 'initial_std_m', 'fix_std_m', 'velocity_error_std_mps'):
            if not getattr(self, name) > 0.0:
                raise ValueError(f'DeadReckoningParams.{name} must be > 0')


@dataclass
class FixEvents:
    """Surfacings of the last step: mask (N,), DR position just before the fix (N, 2) m, DR
    error fix - DR (N, 2) m, dive duration (N,) s, whether the current estimate was updated (N,)."""

    mask: np.ndarray
    dr_ne: np.ndarray
    error_ne: np.ndarray
    interval_s: np.ndarray
    current_updated: np.ndarray


class DeadReckoning:
    """Batch dead reckoning; read the estimate from the attributes after each ``step``.

    position_ne (N, 2) m, depth (N,) m, depth_rate (N,) m/s, velocity_body (N, 3) m/s relative
    to the water (FRD), velocity_ne (N, 2) m/s over ground (relative + current estimate),
    current_ne (N, 2) m/s, position_std (N,) m, time_since_fix (N,) s, events (FixEvents of the
    step); ``velocity_ground_body()`` is the velocity over ground in FRD.
    """

    def __init__(self, n: int, params: DeadReckoningParams = DeadReckoningParams(),
                 model: VelocityObserverModel | None = None,
                 initial_ne: np.ndarray | None = None,
                 prior_current_ne: np.ndarray | None = None) -> None:
        self.n, self.params = n, params
        depth_rate = params.depth_rate
        if params.method == 'rnn':
            if model is None:
                raise ValueError('dead-reckoning method rnn needs a VelocityObserverModel')
            self.observer = LstmObserver(n, model)
            observer_period = model.sample_period_s
            if model.front_end:  # the features must be computed as in training
                depth_rate = DepthRateParams(**model.front_end)
        elif params.method == 'slocum':
            self.observer = SlocumObserver(n, params.slocum)
            observer_period = params.observer_period_s
        else:
            self.observer = OracleObserver(n)
            observer_period = params.observer_period_s
        ratio = observer_period / params.step_period_s
        if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(f'observer period {observer_period} s is not a whole number of '
                             f'steps of {params.step_period_s} s')
        self.observer_period_s = observer_period
        self._steps_per_sample = int(round(ratio))
        self.features = ObserverFeatures(n)
        self.depth_filter = DepthRateFilter(n, depth_rate)
        self.current = current_estimator(n, prior_current_ne, params.current)
        self.position_ne = (np.zeros((n, 2)) if initial_ne is None else
                            np.broadcast_to(np.asarray(initial_ne, dtype=float), (n, 2)).copy())
        self.depth = np.zeros(n)
        self.depth_rate = np.zeros(n)
        self.euler = np.zeros((n, 3))
        self.velocity_ne = np.zeros((n, 2))
        self._floating = np.ones(n, dtype=bool)
        self.current_ne = self.current.estimate.copy()
        self.time_since_fix = np.zeros(n)
        self.has_fix = np.zeros(n, dtype=bool)
        self.last_feature_row: np.ndarray | None = None
        self._fix_ne = self.position_ne.copy()
        self._fix_t = np.full(n, np.nan)
        self._relative_displacement = np.zeros((n, 2))
        self._step_index = 0
        self._t: float | None = None
        self._quiet = FixEvents(np.zeros(n, dtype=bool), np.full((n, 2), np.nan),
                                np.full((n, 2), np.nan), np.full(n, np.nan), np.zeros(n, dtype=bool))
        self.events = self._quiet

    @property
    def is_observer_step(self) -> bool:
        """True if the next ``step`` updates the observer."""
        return self._step_index % self._steps_per_sample == 0

    def step(self, t: float, euler: np.ndarray, omega_frd: np.ndarray, force_frd: np.ndarray,
             depth: np.ndarray, actuators: np.ndarray, gps_ne: np.ndarray | None = None,
             true_relative_velocity: np.ndarray | None = None) -> None:
        """Advance to time t (s) with this step's measurements (see the module docstring)."""
        p = self.params
        dt = 0.0 if self._t is None else t - self._t
        self._t = t
        self.euler = np.asarray(euler, dtype=float).reshape(self.n, 3)
        self.features.add_imu(self.euler, omega_frd, force_frd)
        if self._step_index % self._steps_per_sample == 0:
            z, zdot = self.depth_filter.update(np.asarray(depth, dtype=float).reshape(self.n),
                                               self.observer_period_s)
            self.depth, self.depth_rate = z, zdot
            row = self.features.sample(actuators, z, zdot)
            self.last_feature_row = row
            self.observer.update(row, self.euler, zdot, true_relative_velocity)
        self._step_index += 1
        self._floating = floating = self.depth < p.surface_depth_m
        v_rel = self.observer.velocity_ne(self.euler)
        if floating.any():
            v_rel[floating] = 0.0
        self.current_ne = self.current.at(t).copy()
        self.velocity_ne = v_rel + self.current_ne
        self.position_ne = self.position_ne + self.velocity_ne * dt
        self._relative_displacement += v_rel * dt
        self.time_since_fix += dt
        self.events = self._quiet
        if gps_ne is not None:
            self._apply_fixes(t, np.asarray(gps_ne, dtype=float).reshape(self.n, 2))

    @property
    def velocity_body(self) -> np.ndarray:
        """Estimated body FRD velocity through the water (N, 3), m/s (0 while floating)."""
        v = self.observer.velocity_body(self.euler, self.depth_rate)
        v[self._floating] = 0.0
        return v

    @property
    def position_std(self) -> np.ndarray:
        """1-sigma horizontal position error per axis (N,), m, growing while submerged."""
        p = self.params
        growth = p.velocity_error_std_mps ** 2 + self.current.variance_at(self._t or 0.0)
        base = np.where(self.has_fix, p.fix_std_m, p.initial_std_m)
        return np.sqrt(base ** 2 + growth * self.time_since_fix ** 2)

    def velocity_ground_body(self) -> np.ndarray:
        """Estimated velocity over ground in body FRD (N, 3), m/s: relative + R^T current."""
        c = np.column_stack([self.current_ne, np.zeros(self.n)])
        return self.velocity_body + body_velocity_from_ned(c, *self.euler.T)

    def _apply_fixes(self, t: float, gps_ne: np.ndarray) -> None:
        p = self.params
        new = np.all(np.isfinite(gps_ne), axis=1)
        if not new.any():
            return
        gap = t - self._fix_t
        surfacing = new & self.has_fix & (gap >= p.dive_gap_s)
        if surfacing.any():
            err = np.where(surfacing[:, None], gps_ne - self.position_ne, np.nan)
            learn = surfacing if p.estimate_current else np.zeros_like(surfacing)
            updated = self.current.update(t, learn, gps_ne - self._fix_ne,
                                          self._relative_displacement, np.where(surfacing, gap, np.nan))
            dr_ne = np.where(surfacing[:, None], self.position_ne, np.nan)
            self.events = FixEvents(surfacing, dr_ne, err, np.where(surfacing, gap, np.nan), updated)
        self.position_ne[new] = gps_ne[new]
        self._fix_ne[new] = gps_ne[new]
        self._fix_t[new] = t
        self._relative_displacement[new] = 0.0
        self.time_since_fix[new] = 0.0
        self.has_fix |= new
        self.current_ne = self.current.at(t).copy()


def model_velocity_error_std(model: VelocityObserverModel, default: float) -> float:
    """Observer error for the covariance growth: the model's test RMSE (m/s) if recorded."""
    rmse = model.training.get('test_rmse_mps', {}) if model.training else {}
    values = [float(rmse[k]) for k in ('surge', 'sway') if k in rmse]
    return math.hypot(*values) if values else default


def default_params(method: str, model: VelocityObserverModel | None = None,
                   step_period_s: float = 0.1) -> DeadReckoningParams:
    """The parameters the dead-reckoning node uses when none are set (one source for the node's
    parameter defaults and for the batch mission simulator, so both navigate alike): GPS 3 m,
    the ``auto`` current model with that fix error, the covariance growth from the model's test
    RMSE (rnn; 0.05 m/s for slocum/oracle; also the dive-to-dive sample error of the ``auto``
    model's steady-current test) and the core's depth-rate filter (an rnn model's recorded
    front end replaces it inside ``DeadReckoning``)."""
    sigma_v = model_velocity_error_std(model, 0.03) if model is not None else 0.05
    fix_std_m = 3.0
    return DeadReckoningParams(
        method=method, step_period_s=step_period_s, observer_period_s=0.5, surface_depth_m=0.5,
        dive_gap_s=30.0, initial_std_m=10.0, fix_std_m=fix_std_m, velocity_error_std_mps=sigma_v,
        depth_rate=DepthRateParams(), slocum=SlocumParams(min_pitch_deg=8.0, angle_of_attack_deg=0.0),
        current=CurrentEstimatorParams(prior_std_mps=0.3, random_walk_mps_per_sqrt_h=0.05,
                                       fix_std_m=fix_std_m, auto_change_std_mps=sigma_v,
                                       model='auto'))
