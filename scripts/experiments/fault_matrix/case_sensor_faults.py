"""Behaviour 3, sensor faults: the estimators coast and flag degraded state; the mission goes on
or aborts to the surface by the stated rule (docs/robustness.md).

Two missions in one process, recorded:

- ``coast`` (glider + USV, 240 s, the glider starts diving at 10 m): an IMU gap of 30 s
  (``imu_sensor`` ``faults.gaps_s``), pressure spikes of +-2 bar at three times and at random
  (2 % of the samples; ``pressure_sensor`` ``faults.*``) and an acoustic dropout of two
  minutes (the fault injector marks every fix in the window as no fix). Expected: dead
  reckoning coasts through the gap and flags ``imu`` degraded (WARN at its start, OK at its
  end), every spike is rejected by dead reckoning and by the autopilot, the target estimator
  coasts and flags it, no abort, the glider keeps to its depth band and the USV to the glider.
- ``abort`` (glider only, 450 s, starts at the surface): no GPS fix for the first 200 s
  (``gps_sensor`` ``faults.no_fix_s``) with the guidance waiting 40 s for one
  (``fix_timeout_s``), then an IMU gap of 120 s from 120 s. Expected: the glider dives on
  without a fix (WARN), the navigation's position std grows while it has none, and 60 s into
  the gap the autopilot aborts to the surface (ERROR), the guidance ends the mission at its next
  tick (ABORTED, ERROR; nothing after it) and the glider surfaces.
"""
from __future__ import annotations

import traceback
from pathlib import Path
from typing import Any

import numpy as np

from fm_inprocess import GraphRun, mission, run_graph
from fm_table import Row

GROUP = '3 sensor faults'
IMU_GAP_S = (60.0, 90.0)
SPIKES_S = [40.0, 100.0, 150.0]
SPIKE_PROBABILITY = 0.02
ACOUSTIC_DROPOUT_S = (60.0, 180.0)
COAST_S = 240.0
NO_FIX_S = (0.0, 200.0)
FIX_TIMEOUT_S = 40.0
ABORT_GAP_S = (120.0, 240.0)
ABORT_S = 450.0
DEPTH_LIMIT_M = 65.0
LEVELS = {0: 'OK', 1: 'WARN', 2: 'ERROR'}


def run_coast(tmp: Path, domain_id: int) -> GraphRun:
    cfg = mission({'duration_s': COAST_S, 'seed': 11, 'glider': {'start': {'depth_m': 10.0}}})
    params = {'imu_sensor': {'faults.gaps_s': list(IMU_GAP_S)},
              'pressure_sensor': {'faults.spikes_s': SPIKES_S,
                                  'faults.spike_probability': SPIKE_PROBABILITY}}
    dropout = f'usv_acoustic_fix {ACOUSTIC_DROPOUT_S[0]} {ACOUSTIC_DROPOUT_S[1]} pose.covariance[0]=-1'
    return run_graph(cfg, tmp, domain_id, params=params, faults=[dropout], record=True)


def run_abort(tmp: Path, domain_id: int) -> GraphRun:
    cfg = mission({'duration_s': ABORT_S, 'seed': 12, 'usv': {'enabled': False}})
    params = {'gps_sensor': {'faults.no_fix_s': list(NO_FIX_S)},
              'guidance': {'fix_timeout_s': FIX_TIMEOUT_S},
              'imu_sensor': {'faults.gaps_s': list(ABORT_GAP_S)}}
    return run_graph(cfg, tmp, domain_id, params=params, record=True)


def _level(status: Any) -> int:
    lvl = status.level
    return lvl[0] if isinstance(lvl, (bytes, bytearray)) else int(lvl)


def _values(status: Any) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


def truth_depth(bag: Path) -> np.ndarray:
    """(t s, depth m) of the recorded true odometry."""
    from glider_msgs_py.analysis import open_bag

    name = '/glider/truth/odom'
    return np.array([[t / 1e9, -m.pose.pose.position.z]
                     for t, m in open_bag(bag, topics=[name]).decoded(name)])


def nav_error_m(bag: Path, times_s: list[float]) -> list[float]:
    """Horizontal |navigation estimate - truth| (m) at the given stamps (s)."""
    from glider_msgs_py.analysis import open_bag

    names = ['/glider/truth/odom', '/glider/nav/odom']
    b = open_bag(bag, topics=names)
    truth, nav = (dict(b.decoded(n)) for n in names)
    out = []
    for t in times_s:
        k = int(round(t * 1e9))
        a, e = truth[k].pose.pose.position, nav[k].pose.pose.position
        out.append(round(float(np.hypot(a.x - e.x, a.y - e.y)), 2))
    return out


def coast_figures(run: GraphRun, bag: Path) -> dict[str, Any]:
    dr, ap = run.nodes['dead_reckoning'], run.nodes['autopilot']
    pressure = run.nodes['pressure_sensor']
    events = [(t / 1e9, _level(s), s.message) for t, s in run.diagnostics
              if s.name == 'dead_reckoning' and _values(s).get('event') == 'degraded']
    imu_events = [e for e in events if 'IMU' in e[2]]
    te = [(t / 1e9, _level(s), s.message) for t, s in run.diagnostics
          if s.name == 'target_estimator' and _values(s).get('event') == 'degraded']
    depth = truth_depth(bag)
    usv, plant = run.nodes['usv_plant'].x[0], run.nodes['glider_plant'].plant.eta[0]
    return {
        'imu_gap_samples_sent': run.nodes['imu_sensor'].counters['fault.gap_samples'],
        'dr_gap_samples': dr.counters['gap.glider_imu'],
        'autopilot_gap_samples': ap.counters['gap.glider_imu'],
        'dr_imu_events': imu_events,
        'spikes_sent': pressure.counters['fault.spikes'],
        'dr_pressure_rejected': dr.counters['rejected.glider_pressure'],
        'autopilot_pressure_rejected': ap.counters['rejected.glider_pressure'],
        'aborted': ap.aborted,
        'nav_position_std_m': round(float(dr.core.position_std[0]), 2),
        'nav_error_at_gap_start_end_m': nav_error_m(bag, list(IMU_GAP_S)),
        'target_estimator_events': te,
        'acoustic_dropout_injected': run.injector.injected['usv_acoustic_fix'],
        'max_depth_m': round(float(depth[:, 1].max()), 2),
        'final_depth_m': round(float(depth[-1, 1]), 2),
        'usv_range_m': round(float(np.hypot(usv[0] - plant[0], usv[1] - plant[1])), 1),
        'wall_s': round(run.wall_s, 1)}


def abort_figures(run: GraphRun, bag: Path) -> dict[str, Any]:
    guidance = [(t / 1e9, _level(s), s.message) for t, s in run.diagnostics
                if s.name == 'guidance' and _values(s).get('event') == 'transition']
    aborts = [(t / 1e9, _level(s), s.message) for t, s in run.diagnostics
              if s.name == 'autopilot' and _values(s).get('event') == 'abort']
    depth = truth_depth(bag)
    stds = [(t / 1e9, float(_values(s)['position_std_m'])) for t, s in run.diagnostics
            if s.name == 'dead_reckoning' and 'position_std_m' in _values(s)]
    after_abort = depth[depth[:, 0] >= (aborts[0][0] if aborts else np.inf)]
    return {'guidance_transitions': guidance, 'aborts': aborts,
            'max_depth_m': round(float(depth[:, 1].max()), 2),
            'max_depth_after_abort_m': round(float(after_abort[:, 1].max()), 2) if len(after_abort) else None,
            'final_depth_m': round(float(depth[-1, 1]), 2),
            'nav_position_std_m': stds,
            'gps_denied_samples': run.nodes['gps_sensor'].counters['fault.denied_samples'],
            'wall_s': round(run.wall_s, 1)}


def coast_rows(fig: dict[str, Any]) -> list[Row]:
    gap_s = IMU_GAP_S[1] - IMU_GAP_S[0]
    ev = fig['dr_imu_events']
    imu_ok = (fig['dr_gap_samples'] == fig['imu_gap_samples_sent'] == int(gap_s * 10)
              and len(ev) == 2 and ev[0][1] == 1 and ev[1][1] == 0
              and abs(ev[0][0] - IMU_GAP_S[0]) < 0.5 and abs(ev[1][0] - IMU_GAP_S[1]) < 0.5
              and fig['aborted'] is None)
    spikes_ok = (fig['spikes_sent'] >= len(SPIKES_S)
                 and fig['dr_pressure_rejected'] == fig['autopilot_pressure_rejected'] == fig['spikes_sent'])
    te = fig['target_estimator_events']
    t0, t1 = ACOUSTIC_DROPOUT_S
    acoustic_ok = (len(te) >= 2 and te[0][1] == 1 and t0 + 25.0 <= te[0][0] <= t0 + 35.0
                   and te[1][1] == 0 and t1 <= te[1][0] <= t1 + 10.0 and fig['usv_range_m'] < 300.0)
    band_ok = fig['max_depth_m'] <= DEPTH_LIMIT_M
    return [
        Row(GROUP, 'IMU gap 30 s', 'dead reckoning coasts, flags imu degraded (WARN at start, OK at '
            'end); autopilot holds the attitude; no abort (< 60 s); mission goes on',
            f'{fig["dr_gap_samples"]} gap samples coasted (DR), {fig["autopilot_gap_samples"]} '
            f'(autopilot); events {[(round(t, 1), lvl) for t, lvl, _ in ev]}; abort: '
            f'{fig["aborted"] or "none"}; DR error {fig["nav_error_at_gap_start_end_m"][0]} m at the '
            f'start, {fig["nav_error_at_gap_start_end_m"][1]} m at the end; depth max {fig["max_depth_m"]} m',
            f'{gap_s:.0f} s of IMU samples (the sensor had none)', imu_ok and band_ok, fig),
        Row(GROUP, 'pressure spikes +-2 bar', 'every spike rejected by dead reckoning and '
            'autopilot, depth carried on, mission goes on',
            f'{fig["spikes_sent"]} spikes sent, rejected: DR {fig["dr_pressure_rejected"]}, '
            f'autopilot {fig["autopilot_pressure_rejected"]}', '-', spikes_ok, fig),
        Row(GROUP, 'acoustic dropout 2 min', 'target estimator coasts, flags it after 30 s '
            '(WARN) and recovers (OK); the USV stays with the glider',
            f'{fig["acoustic_dropout_injected"]} pings without fix; events '
            f'{[(round(t, 1), lvl) for t, lvl, _ in te[:2]]}; USV range {fig["usv_range_m"]} m at the end',
            f'{t1 - t0:.0f} s of acoustic fixes', acoustic_ok, fig)]


def abort_rows(fig: dict[str, Any]) -> list[Row]:
    tr = fig['guidance_transitions']
    nofix = [t for t in tr if 'no GPS fix' in t[2]]
    nofix_ok = (bool(nofix) and nofix[0][1] == 1
                and abs(nofix[0][0] - FIX_TIMEOUT_S) <= 1.0)
    stds = fig['nav_position_std_m']
    without_fix = [v for t, v in stds if FIX_TIMEOUT_S < t < ABORT_GAP_S[0] + 60.0]
    grew = bool(stds) and bool(without_fix) and max(without_fix) > stds[0][1]
    ab = fig['aborts']
    abort_t = ABORT_GAP_S[0] + 60.0
    ended = [t for t in tr if '-> ABORTED' in t[2]]
    ended_ok = (len(ended) == 1 and ended[0][1] == 2 and tr[-1] == ended[0] and bool(ab)
                and 0.0 < ended[0][0] - ab[0][0] <= 1.0)
    abort_ok = (len(ab) == 1 and ab[0][1] == 2 and abs(ab[0][0] - abort_t) <= 1.0 and ended_ok
                and fig['final_depth_m'] < 1.5 and fig['max_depth_m'] <= DEPTH_LIMIT_M)
    return [
        Row(GROUP, 'GPS without fix for a whole surfacing', f'guidance waits fix_timeout_s '
            f'({FIX_TIMEOUT_S:g} s), dives on to the same target (WARN), DR position std grows',
            f'{nofix[0][2] if nofix else "no such transition"} at '
            f'{nofix[0][0] if nofix else "-"} s; DR position std {stds[0][1] if stds else "?"} m at '
            f'the start -> {max(without_fix) if without_fix else "?"} m without a fix', 'the fix of the first surfacing', nofix_ok and grew, fig),
        Row(GROUP, 'IMU gap 120 s -> abort', f'autopilot aborts to the surface {abort_t - ABORT_GAP_S[0]:.0f} s '
            'into the gap (ERROR); the guidance ends the mission at its next tick (ABORTED, ERROR, '
            'the last transition); glider surfaces and stays there',
            f'{ab[0][2] if ab else "no abort"} at {ab[0][0] if ab else "-"} s; guidance: '
            + (f'{ended[0][2].split(":")[0]} ({LEVELS.get(ended[0][1], ended[0][1])}) at {ended[0][0]} s, '
               f'{"its last transition" if tr[-1] == ended[0] else "NOT its last transition"}'
               if ended else 'no ABORTED transition')
            + f'; final depth {fig["final_depth_m"]} m (max after the abort {fig["max_depth_after_abort_m"]} m)',
            'the rest of the mission (by the rule)', abort_ok, fig)]


def run(out: Path, domain_id: int, quick: bool = False) -> list[Row]:
    """Both missions (quick and full are the same)."""
    rows: list[Row] = []
    for name, fn, to_rows, fig_fn, dom in (('coast', run_coast, coast_rows, coast_figures, domain_id),
                                           ('abort', run_abort, abort_rows, abort_figures, domain_id + 1)):
        work = out / 'sensor_faults' / name
        work.mkdir(parents=True, exist_ok=True)
        try:
            graph = fn(work, dom)
            rows += to_rows(fig_fn(graph, work / 'bag'))
        except Exception as exc:
            rows.append(Row(GROUP, f'{name} mission', 'runs to its end', f'{type(exc).__name__}: {exc}',
                            'the rest of the run', False, {'traceback': traceback.format_exc()[-2000:]}))
    return rows
