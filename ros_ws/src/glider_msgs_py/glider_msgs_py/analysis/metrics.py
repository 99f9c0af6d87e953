"""The metrics of one run, computed from the recorded TRUE position (never from an estimate).

``evaluate(run)`` returns an ``Evaluation``: ``metrics`` (a JSON-ready dict whose keys are the
names docs/evaluation.md lists: ``cross_track_mean_abs_m``, ``cross_track_rms_m``,
``waypoints_reached``, ``surfacings``, ``dr_error_at_surfacing_m``, ``dr_error_pct_distance``,
``usv_range_m`` with p50/p95/max, ``acoustic_in_range_share``, ``actuator_travel``,
``pump_energy_J``, ``duration_s``, ``rtf``, ...) and the series the plots draw. A value the bag
cannot give (no USV, no GPS) is None, with a note saying why.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..stamps import NS_PER_S
from ..topics import ACOUSTIC, DEAD_RECKONING
from .actuators import PumpEnergyParams, pump_work, travel
from .cross_track import CrossTrack, error_stats, true_cross_track
from .mission_events import (ABORTED, DONE, ENDED, reported_surfacings, state_at, transitions,
                             waypoints_reached)
from .run_data import RunData
from .series import PathVersion
from .surfacing import Dive, SurfacingParams, dives, nav_error, surfacing_rows
from .usv_range import DEFAULT_ACOUSTIC_RANGE_M, fix_share, in_range_share, range_stats, ranges


@dataclass(frozen=True)
class EvaluationParams:
    """surfacing: dive/surface depth thresholds; pump: energy model; acoustic_range_m: maximum
    slant range (m) of the acoustic positioning (None: the acoustic node's parameter in
    params.yaml, else 300 m)."""

    surfacing: SurfacingParams = SurfacingParams()
    pump: PumpEnergyParams = PumpEnergyParams()
    acoustic_range_m: float | None = None


@dataclass
class Evaluation:
    """Metrics and the series behind them (for the plots)."""

    run: RunData
    metrics: dict[str, Any]
    paths: list[PathVersion]
    cross: CrossTrack | None = None
    following: np.ndarray | None = None           # truth samples counted for the cross-track
    dives: list[Dive] = field(default_factory=list)
    nav_error: tuple[np.ndarray, np.ndarray] | None = None
    usv_range: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
    acoustic_range_m: float = DEFAULT_ACOUSTIC_RANGE_M


def _stats(values: list[float]) -> dict[str, Any]:
    v = np.array([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return {'values': [], 'mean': None, 'median': None, 'max': None}
    return {'values': v.tolist(), 'mean': float(v.mean()), 'median': float(np.median(v)),
            'max': float(v.max())}


def _paths(run: RunData) -> list[PathVersion]:
    if run.paths:
        return run.paths
    wps = run.mission_value('glider', 'waypoints')
    if isinstance(wps, list) and len(wps) >= 2:
        run.notes.append('no path topic: the cross-track uses the waypoints of mission.yaml')
        return [PathVersion(0, np.asarray(wps, dtype=float).reshape(-1, 2))]
    return []


def _acoustic_range(run: RunData, override: float | None) -> float:
    if override is not None:
        return float(override)
    value = run.bag.node_params(ACOUSTIC).get('acoustic.max_range_m')
    try:
        return float(value) if value is not None else DEFAULT_ACOUSTIC_RANGE_M
    except (TypeError, ValueError):
        return DEFAULT_ACOUSTIC_RANGE_M


def _run_section(run: RunData) -> dict[str, Any]:
    t = run.truth.t_ns
    s = run.bag.summary if isinstance(run.bag.summary, dict) else {}
    return {
        'bag': str(run.bag.path),
        'closed_cleanly': run.bag.closed_cleanly,
        'problems': list(run.bag.problems),
        'duration_s': float((t[-1] - t[0]) / NS_PER_S) if len(t) else 0.0,
        'sim_s': s.get('sim_s'), 'wall_s': s.get('wall_s'), 'rtf': s.get('rtf'),
        'exit_code': s.get('exit_code'),
        # what the dead-reckoning node ran with (a replay may have changed it), else the mission's
        'navigation_method': (run.bag.node_params(DEAD_RECKONING).get('method')
                              or run.mission_value('glider', 'navigation', 'method')),
        'guidance_law': run.mission_value('glider', 'guidance', 'law'),
    }


def _cross_track_section(run: RunData, ev: Evaluation, trs) -> dict[str, Any]:
    out: dict[str, Any] = {'cross_track_mean_abs_m': None, 'cross_track_rms_m': None,
                           'cross_track_max_abs_m': None, 'cross_track_legs': []}
    if not ev.paths:
        run.notes.append('no path (topic or mission.yaml): no cross-track error')
        return out
    truth = run.truth
    ct = true_cross_track(truth.t_ns, truth.ned[:, :2], ev.paths, run.cross_track)
    following = ~np.isin(state_at(truth.t_s, trs), ENDED)
    ev.cross, ev.following = ct, following
    overall = error_stats(ct.cross_left_m[following])
    out.update({'cross_track_mean_abs_m': overall['mean_abs_m'], 'cross_track_rms_m': overall['rms_m'],
                'cross_track_max_abs_m': overall['max_abs_m']})
    dt = float(np.median(np.diff(truth.t_ns))) / NS_PER_S if len(truth) > 1 else 0.0
    for v, path in enumerate(ev.paths):
        for k in range(1, len(path.waypoints_ne)):
            sel = following & (ct.version == v) & (ct.leg == k)
            if not sel.any():
                continue
            st = error_stats(ct.cross_left_m[sel])
            out['cross_track_legs'].append({
                'path_version': v, 'leg': k, 'from_ne': path.waypoints_ne[k - 1].tolist(),
                'to_ne': path.waypoints_ne[k].tolist(), 'mean_abs_m': st['mean_abs_m'],
                'rms_m': st['rms_m'], 'max_abs_m': st['max_abs_m'], 'duration_s': st['samples'] * dt})
    return out


def _waypoint_section(run: RunData, ev: Evaluation, trs) -> dict[str, Any]:
    reached = waypoints_reached(trs)
    if not trs and run.cross_track is not None and len(run.cross_track.leg):
        # no mission reports: count the guidance's target advances instead
        legs = run.cross_track.leg
        idx = np.flatnonzero(np.diff(legs) > 0) + 1
        reached = [(float(run.cross_track.t_ns[i] / NS_PER_S), int(legs[i - 1])) for i in idx]
    miss = []
    last = ev.paths[-1].waypoints_ne if ev.paths else None
    for t_s, k in reached:
        i = int(np.clip(np.searchsorted(run.truth.t_s, t_s), 0, len(run.truth) - 1))
        v = int(np.clip(np.searchsorted([p.t_ns for p in ev.paths], t_s * NS_PER_S, side='right') - 1,
                        0, None)) if ev.paths else 0
        w = ev.paths[v].waypoints_ne if ev.paths else None
        if w is not None and k < len(w):
            miss.append(float(np.hypot(*(run.truth.ned[i, :2] - w[k]))))
    return {'waypoints_reached': len(reached),
            'waypoints_total': (len(last) - 1) if last is not None else None,
            'mission_done': any(tr.to_state == DONE for tr in trs),
            'mission_aborted': any(tr.to_state == ABORTED for tr in trs),
            'waypoint_true_distance_at_reach_m': miss}


def _dr_section(run: RunData, ev: Evaluation, params: EvaluationParams) -> dict[str, Any]:
    ev.dives = dives(run.truth.ned[:, 2], params.surfacing)
    rows = surfacing_rows(run.truth, run.nav, run.gps, ev.dives, reported_surfacings(run.diagnostics))
    out: dict[str, Any] = {
        'surfacings': sum(1 for d in ev.dives if d.end is not None),
        'dr_error_at_surfacing_m': _stats([r.get('dr_error_m') for r in rows]),
        'dr_error_pct_distance': _stats([r.get('dr_error_pct_distance') for r in rows]),
        'dr_surfacings': rows, 'nav_error_m': None}
    if run.nav is not None and len(run.nav):
        ev.nav_error = nav_error(run.truth, run.nav)
        e = ev.nav_error[1]
        if e.size:
            out['nav_error_m'] = {'mean': float(e.mean()), 'rms': float(np.sqrt(np.mean(e * e))),
                                  'max': float(e.max()), 'final': float(e[-1])}
    return out


def _usv_section(run: RunData, ev: Evaluation, params: EvaluationParams) -> dict[str, Any]:
    ev.acoustic_range_m = _acoustic_range(run, params.acoustic_range_m)
    out: dict[str, Any] = {'usv_range_m': range_stats([]), 'acoustic_in_range_share': None,
                           'acoustic_max_range_m': ev.acoustic_range_m,
                           'acoustic_fix_share': fix_share(run.acoustic)}
    if run.usv is None or not len(run.usv):
        return out
    ev.usv_range = ranges(run.truth, run.usv)
    out['usv_range_m'] = range_stats(ev.usv_range[1])
    out['acoustic_in_range_share'] = in_range_share(ev.usv_range[2], ev.acoustic_range_m)
    return out


def _actuator_section(run: RunData, params: EvaluationParams) -> dict[str, Any]:
    out: dict[str, Any] = {'actuator_travel': None, 'pump_energy_J': None,
                           'pump_hydraulic_work_J': None, 'pump_pumped_out_l': None,
                           'pump_efficiency': params.pump.efficiency}
    a = run.actuators
    if a is None or not len(a.t_ns):
        return out
    units = {'mass_shifter': 'm', 'mass_roller': 'rad', 'buoyancy_pump': 'kg'}
    out['actuator_travel'] = {f'{n}_{units.get(n, "1")}': travel(a.column(n)) for n in a.names}
    t, ia, it = np.intersect1d(a.t_ns, run.truth.t_ns, return_indices=True)
    w = pump_work(a.column('buoyancy_pump')[ia], run.truth.ned[it, 2], params.pump)
    out.update({'pump_energy_J': w['energy_J'], 'pump_hydraulic_work_J': w['hydraulic_work_J'],
                'pump_pumped_out_l': w['pumped_out_l']})
    return out


def evaluate(run: RunData, params: EvaluationParams = EvaluationParams()) -> Evaluation:
    """All metrics of a run (see the module docstring)."""
    ev = Evaluation(run=run, metrics={}, paths=_paths(run))
    trs = transitions(run.diagnostics)
    m = ev.metrics
    m.update(_run_section(run))
    m.update(_cross_track_section(run, ev, trs))
    m.update(_waypoint_section(run, ev, trs))
    m.update(_dr_section(run, ev, params))
    m.update(_usv_section(run, ev, params))
    m.update(_actuator_section(run, params))
    m['topics'] = run.bag.counts
    m['notes'] = list(run.notes)
    return ev
