"""The dead-reckoning comparison: estimators side by side on the same held-out missions.

Every estimator (Slocum, RNN, oracle; optionally variants without current estimation) runs
the same batch core on the same sensor samples of the same flight, so their errors at each
surfacing compare like for like. The held-out missions use seeds, patterns and currents of
their own (constant, depth profile, tidal) and the estimators never see the current: the
first dive starts with a zero prior, later ones use the DR-vs-GPS estimate.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from glider_gnc.navigation import DeadReckoning, DeadReckoningParams, VelocityObserverModel
from glider_gnc.navigation.dead_reckoning import default_params
from glider_gnc.navigation.evaluation import SurfacingLog

from .missions import MissionPlan
from .simulate import TICK_S, Tick

CURRENT_CLASSES = ('constant', 'profile', 'tidal')
ESTIMATORS = ('slocum', 'rnn', 'oracle')


def held_out_current(kind: str, rng: np.random.Generator) -> dict[str, Any]:
    """A realistic current the observers were not trained on (own seeds): constant 0.15-0.35
    m/s; a sheared profile (surface 0.2-0.4 m/s turning up to 120 deg and weakening with
    depth); a tide (mean 0.1-0.2 m/s plus an M2 ellipse of 0.1-0.2 m/s)."""
    direction = float(rng.uniform(0.0, 360.0))
    if kind == 'constant':
        return {'type': 'constant', 'speed_mps': float(rng.uniform(0.15, 0.35)), 'direction_deg': direction}
    if kind == 'profile':
        top = float(rng.uniform(0.2, 0.4))
        turn = float(rng.uniform(-120.0, 120.0))
        return {'type': 'profile', 'depths_m': [0.0, 20.0, 60.0],
                'speeds_mps': [top, 0.7 * top, 0.35 * top],
                'directions_deg': [direction, direction + 0.5 * turn, direction + turn]}
    if kind == 'tidal':
        return {'type': 'tidal', 'speed_mps': float(rng.uniform(0.1, 0.2)), 'direction_deg': direction,
                'amplitude_mps': float(rng.uniform(0.1, 0.2)),
                'tidal_direction_deg': float(rng.uniform(0.0, 360.0)), 'minor_mps': 0.03,
                'period_h': 12.42, 'phase_deg': float(rng.uniform(0.0, 360.0))}
    raise ValueError(f'unknown current class {kind!r}; known: {CURRENT_CLASSES}')


def evaluation_plans(per_class: int, hours: float, seed: int = 9000, depth_max_m: float = 60.0,
                     cycles: tuple[int, int] = (2, 3)) -> list[MissionPlan]:
    """``per_class`` missions per current class: straight lines (thesis case 1), squares,
    zig-zags and mixed programmes, ``cycles`` (min, max) dive/climb cycles between surfacings
    in 5 m - ``depth_max_m``."""
    rng = np.random.default_rng(seed)
    patterns = ('straight', 'square', 'zigzag', 'mixed', 'straight', 'square')
    plans = []
    for kind in CURRENT_CLASSES:
        for j in range(per_class):
            pattern = patterns[j % len(patterns)]
            plans.append(MissionPlan(
                name=f'eval_{kind}_{j}', pattern=pattern, duration_s=hours * 3600.0,
                heading_deg=float(rng.uniform(-180.0, 180.0)), leg_s=float(rng.uniform(1200.0, 2400.0)),
                turn_deg=float(rng.choice([-90.0, 90.0])) if pattern != 'zigzag' else 35.0,
                spiral_gamma_deg=25.0, pitch_deg=float(rng.uniform(20.0, 30.0)),
                depth_min_m=5.0, depth_max_m=depth_max_m,
                cycles_per_surfacing=int(rng.integers(cycles[0], cycles[1] + 1)),
                surface_hold_s=30.0, current=held_out_current(kind, rng), seed=seed + len(plans)))
    return plans


def estimator_params(method: str, model: VelocityObserverModel | None,
                     estimate_current: bool = True,
                     current_model: str = 'constant') -> DeadReckoningParams:
    """The node's default dead-reckoning parameters for ``method`` (and current model)."""
    p = default_params(method, model, TICK_S)
    return replace(p, estimate_current=estimate_current,
                   current=replace(p.current, model=current_model))


class EstimatorBank:
    """Consumer of ``MissionBatch.run``: steps every estimator, scores the surfacings, samples
    the error growth every ``track_period_s`` and the observers' velocities (2 Hz)."""

    def __init__(self, plans: list[MissionPlan], model: VelocityObserverModel,
                 variants: bool = True, track_period_s: float = 10.0) -> None:
        n = self.n = len(plans)
        self.labels = [{'mission': p.name, 'pattern': p.pattern,
                        'current': str(dict(p.current)['type'])} for p in plans]
        self.estimators: dict[str, DeadReckoning] = {}
        for method in ESTIMATORS:
            m = model if method == 'rnn' else None
            self.estimators[method] = DeadReckoning(n, estimator_params(method, m), m)
        if variants:
            for method in ('slocum', 'rnn'):
                m = model if method == 'rnn' else None
                self.estimators[f'{method}_no_current'] = DeadReckoning(
                    n, estimator_params(method, m, estimate_current=False), m)
            # the current extrapolated with its rate of change (navigation.current_trend)
            self.estimators['rnn_trend'] = DeadReckoning(
                n, estimator_params('rnn', model, current_model='trend'), model)
            self.estimators['rnn_auto'] = DeadReckoning(
                n, estimator_params('rnn', model, current_model='auto'), model)
        self.surfacings = SurfacingLog(n)
        self.track_ticks = int(round(track_period_s / TICK_S))
        self.track: dict[str, list[np.ndarray]] = {'t': [], 'truth_ne': [], 'since_fix': [],
                                                   'depth': []}
        for name in self.estimators:
            self.track[name] = []
        self.velocity: dict[str, list[np.ndarray]] = {'t': [], 'true': [], 'rnn': [], 'slocum': []}

    def __call__(self, tick: Tick) -> None:
        sample = self.estimators['rnn'].is_observer_step
        for name, dr in self.estimators.items():
            dr.step(tick.t, tick.euler, tick.omega, tick.force, tick.depth, tick.actuators,
                    tick.gps_ne, tick.nu_r if name.startswith('oracle') else None)
        new_fix = np.isfinite(tick.gps_ne[:, 0])
        self.surfacings.update(tick.t, tick.truth_ne, new_fix, self.estimators, tick.current_ne,
                               self.labels)
        if tick.k % self.track_ticks == 0:
            self.track['t'].append(tick.t)
            self.track['truth_ne'].append(tick.truth_ne.copy())
            self.track['depth'].append(tick.truth_depth.copy())
            self.track['since_fix'].append(self.estimators['rnn'].time_since_fix.copy())
            for name, dr in self.estimators.items():
                self.track[name].append(dr.position_ne.copy())
        if sample:
            self.velocity['t'].append(tick.t)
            self.velocity['true'].append(tick.nu_r[:, :2].copy())
            self.velocity['rnn'].append(self.estimators['rnn'].velocity_body[:, :2].copy())
            self.velocity['slocum'].append(self.estimators['slocum'].velocity_body[:, :2].copy())

    def arrays(self) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """(track, velocity) series as arrays: (T,) times, (T, N, ...) values."""
        track = {k: np.array(v) for k, v in self.track.items()}
        vel = {k: np.array(v) for k, v in self.velocity.items()}
        return track, vel


def ratio_to_slocum(rows: list[dict[str, Any]], method: str = 'rnn') -> dict[str, float]:
    """On the same dives: median of error(method) / error(slocum), the ratio of the medians and
    the share of dives where the method's error is at most half of Slocum's."""
    pairs = np.array([(r[f'{method}_error_m'], r['slocum_error_m']) for r in rows
                      if f'{method}_error_m' in r and 'slocum_error_m' in r])
    if pairs.size == 0:
        return {}
    ratio = pairs[:, 0] / np.maximum(pairs[:, 1], 1e-9)
    return {'median_ratio': float(np.median(ratio)),
            'ratio_of_medians': float(np.median(pairs[:, 0]) / max(np.median(pairs[:, 1]), 1e-9)),
            'share_at_most_half': float(np.mean(ratio <= 0.5)), 'dives': int(len(ratio))}
