#!/usr/bin/env python3
"""Current sweep of Table 4.1 / Fig. 4.8: 3 speeds x 7 directions x {LOS, ILOS} = 42 runs.

    scripts/experiments/current_sweep/run.py --out runs/experiments/current_sweep
    scripts/experiments/current_sweep/run.py --out /tmp/sweep --quick          # for tests
    scripts/experiments/current_sweep/run.py --graph --runs 0,9 --out runs/sweep_graph
    scripts/experiments/current_sweep/run.py --truth-bound --out runs/sweep   # + true-feedback runs

The straight path of case 2, 2 km long as in the paper ((0, 0) -> (2000, 0) m from (0, 100 m)
heading 0), in a constant
current of 0.1, 0.2 or 0.4 m/s towards 0, 30, 90, 150, 210, 270 or 330 deg, with LOS and ILOS
(Lambda = 15 m, k_i = 0.05), guidance on the learned dead reckoning (``--navigation rnn``),
which does not know the current and estimates it from its surfacings; sensor noise on; the
surfacing plan of glider_gnc.mission_sim.thesis_cases (300 s first dive, <= 1200 s dives,
R = 50 m). The gliders fly together in batches of the mission simulator, one per worker
process (``--workers``, default 2: the noise realisation of a run depends on its batch, the
statistics do not). The figure per
run is the mean |y_e| of the TRUE position from the start to the end of the mission (or the
time limit), as the thesis' y_bar (paper eq. 20), beside the thesis value; the target of
issue 5 is < 10 m for every run. Also reported: the mean once converged (from the first time
within 10 m of the path after the first GPS re-initialisation, i.e. without the approach from
the 100 m start offset and the first dive with the current still unknown). ``--graph`` flies the selected runs one after the other
through the ROS node graph (scripts/run_mission.py, recorded) and evaluates the bags with
glider_msgs_py.analysis (true cross-track until the mission is done).
Runs at or above the target are listed in results.md with their excess and why (from their own
figures: speed through the water against the cross current, the share of the mean gathered
before convergence, the mean once converged; with ``--truth-bound`` also what the same run gives
with the true position fed to the guidance, which no navigation can beat).
Writes results.json, results.md (the tables) and polar plots into --out.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from glider_gnc.mission_sim import plots
from glider_gnc.mission_sim.sweep import SweepSettings, autopilot_params, run_sweep
from glider_gnc.mission_sim.thesis_cases import (DIVE_S, FIRST_DIVE_S, LOOKAHEAD_M, KI,
                                                 SWEEP_PATH, SWEEP_DIRECTIONS_DEG,
                                                 SWEEP_SPEEDS_MPS, THESIS_CURRENT_MODEL,
                                                 cross_current, current_seed,
                                                 dr_mission, sweep_runs, thesis_value)

REPO = Path(__file__).resolve().parents[3]
TARGET_M = 10.0


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--out', type=Path, default=Path('runs/experiments/current_sweep'))
    ap.add_argument('--quick', action='store_true',
                    help='4 runs (0.2 m/s towards 90 and 270 deg, both laws), 600 s, for tests')
    ap.add_argument('--navigation', default='rnn', choices=('rnn', 'slocum', 'oracle', 'truth'))
    ap.add_argument('--model', default='', help='LSTM model file (default: the shipped one)')
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--first-dive-s', type=float, default=FIRST_DIVE_S)
    ap.add_argument('--dive-s', type=float, default=DIVE_S, help='maximum time submerged per dive')
    ap.add_argument('--duration-s', type=float, default=12000.0, help='time limit of every run')
    ap.add_argument('--workers', type=int, default=min(2, os.cpu_count() or 1),
                    help='processes flying a share of the runs each (default: 2 on 2+ cores)')
    ap.add_argument('--pump-kg', type=float, default=0.3,
                    help='net buoyancy of the dives/climbs (kg; thesis 0.3, the pump allows 0.5)')
    ap.add_argument('--pitch-deg', type=float, default=25.0, help='glide pitch magnitude (deg)')
    ap.add_argument('--truth-bound', action='store_true',
                    help='also fly every run with the true position fed to the guidance: the '
                         'error no navigation can beat (approach, turning, crabbing), per run')
    ap.add_argument('--graph', action='store_true', help='fly through the ROS node graph instead')
    ap.add_argument('--runs', default='', help='with --graph: comma-separated run indices')
    ap.add_argument('--domain-id', type=int, default=None,
                    help='with --graph: ROS_DOMAIN_ID of the runs (default: one of 101-200 '
                         'derived from the process id, apart from a default graph on 0)')
    return ap.parse_args(argv)


def model_digest(args) -> str | None:
    """sha256 of the LSTM model file the rnn runs use (None for the other methods)."""
    if args.navigation != 'rnn':
        return None
    import hashlib
    from glider_gnc.navigation import default_model_path
    path = Path(args.model) if args.model else default_model_path()
    return hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else None


def settings(args) -> SweepSettings:
    return SweepSettings(navigation=args.navigation, model_path=args.model, seed=args.seed,
                         pump_kg=args.pump_kg, pitch_deg=args.pitch_deg)


def graph_mission(r, args, mission, duration) -> tuple[dict, dict]:
    """(mission config, guidance parameter overrides) of one run for scripts/run_mission.py."""
    cfg = {'seed': current_seed(args.seed, r['speed_mps'], r['direction_deg']),
           'duration_s': duration,
           'current': {'type': 'constant', 'speed_mps': r['speed_mps'],
                       'direction_deg': r['direction_deg']},
           'glider': {'start': {'north_m': 0.0, 'east_m': 100.0, 'depth_m': 0.0, 'heading_deg': 0.0},
                      'waypoints': [list(p) for p in SWEEP_PATH],
                      'guidance': {'law': r['law'], 'lookahead_m': LOOKAHEAD_M, 'ki': KI,
                                   'acceptance_radius_m': mission.acceptance_radius_m},
                      'navigation': {'method': args.navigation, 'model': args.model,
                                     'current_model': THESIS_CURRENT_MODEL},
                      'depth_band_m': [mission.depth_min_m, mission.depth_max_m]},
           'usv': {'enabled': False}}
    cfg['glider']['guidance']['pitch_deg'] = mission.pitch_abs_deg
    params = {'guidance': {'ros__parameters': {'first_dive_max_s': mission.first_dive_max_s,
                                               'max_submerged_s': mission.max_submerged_s}}}
    ap = autopilot_params(settings(args))
    if ap is not None:
        params['autopilot'] = {'ros__parameters': {
            'pitch.trim_dive': ap.pitch.trim_dive, 'pitch.trim_climb': ap.pitch.trim_climb,
            'vbs.m_b_dive': ap.vbs.m_b_dive, 'vbs.m_b_climb': ap.vbs.m_b_climb}}
    return cfg, params


def run_graph(runs, args, mission, duration):
    import yaml
    from glider_msgs_py.analysis import evaluate, load_run

    out = []
    for k, r in enumerate(runs):
        work = args.out / 'graph' / f"run{k:02d}_{r['law']}_{r['speed_mps']:g}_{r['direction_deg']:g}"
        work.mkdir(parents=True, exist_ok=True)
        cfg, params = graph_mission(r, args, mission, duration)
        (work / 'mission.yaml').write_text(yaml.safe_dump(cfg, sort_keys=False))
        (work / 'guidance.yaml').write_text(yaml.safe_dump(params, sort_keys=False))
        bag = work / 'bag'
        domain = args.domain_id if args.domain_id is not None else 101 + os.getpid() % 100
        cmd = [sys.executable, str(REPO / 'scripts' / 'run_mission.py'), '--config',
               str(work / 'mission.yaml'), '--record', str(bag), '--quiet',
               '--domain-id', str(domain), '--ros-args', '--params-file', str(work / 'guidance.yaml')]
        print(f"graph run {k + 1}/{len(runs)}: {r}", file=sys.stderr, flush=True)
        code = subprocess.run(cmd, cwd=REPO).returncode
        if code != 0:
            raise SystemExit(f'run_mission.py failed with exit code {code} for {r} (see {work})')
        ev = evaluate(load_run(bag))
        out.append({**r, 'mean_abs_cross_track_m': ev.metrics['cross_track_mean_abs_m'],
                    'max_abs_cross_track_m': ev.metrics['cross_track_max_abs_m'],
                    'bag': str(bag)})
    return out


def miss_reason(r: dict) -> str:
    """Why a run's mean |y_e| is above the target, from its own figures (one line)."""
    v_w = r['speed_through_water_mps']
    cross = abs(r['cross_current_mps'])
    along = r['speed_mps'] * math.cos(math.radians(r['direction_deg']))
    if v_w is None:
        return 'the glider never dived within the run'
    if cross >= v_w:
        return (f'cross current {cross:.2f} m/s >= the glider\'s {v_w:.2f} m/s through the water: '
                'no heading holds the path')
    parts = []
    if r['converged_from_s'] is None:
        parts.append('never within 10 m of the path after the first GPS fix: the whole mean is '
                     'the approach from the 100 m start offset')
    if r['approach_contribution_m'] is not None:
        parts.append(f"approach from the 100 m start offset and first dive with the current "
                     f"unknown: {r['approach_contribution_m']:.1f} m of the mean")
    if r.get('mean_abs_cross_track_converged_m') is not None:
        parts.append(f"once converged {r['mean_abs_cross_track_converged_m']:.1f} m "
                     f"(DR error at the fixes {r['dr_error_at_fixes_mean_m'] or 0.0:.0f} m mean)")
    if along < -0.5 * v_w:
        parts.append(f'head current {-along:.2f} m/s: slow over ground, long dives per metre')
    if cross > 0.5 * v_w:
        parts.append(f'cross current {cross:.2f} m/s: crabbing at a large angle')
    bound = r.get('truth_feedback_mean_abs_cross_track_m')
    if bound is not None:
        parts.append(f'with the true position fed back the same run gives {bound:.1f} m'
                     + (' (above the target: no navigation reaches it)' if bound >= TARGET_M else ''))
    return '; '.join(parts)


def misses_markdown(rows) -> str:
    """The runs at or above the target: by how much and why (and the true-feedback bound)."""
    bound = any('truth_feedback_mean_abs_cross_track_m' in r for r in rows)
    extra = ' true position fed back (m) |' if bound else ''
    lines = ['| law | V_c (m/s) | beta_c (deg) | mean \\|y_e\\| (m) | over target (m) |' + extra
             + ' why |', '|---|---|---|---|---|' + ('---|' if bound else '') + '---|']
    for r in rows:
        if r['below_target']:
            continue
        cell = (f" {r['truth_feedback_mean_abs_cross_track_m']:.1f} |" if bound else '')
        lines.append(f"| {r['law'].upper()} | {r['speed_mps']:g} | {r['direction_deg']:g} | "
                     f"{r['mean_abs_cross_track_m']:.1f} | {r['excess_over_target_m']:.1f} |{cell} "
                     f"{r['why_above_target']} |")
    return '\n'.join(lines) + '\n'


def table_markdown(rows, key: str = 'mean_abs_cross_track_m', thesis: bool = True) -> str:
    """Markdown table of ``key`` (m) per law, direction and speed (with the thesis value)."""
    head = ' ours / thesis (m)' if thesis else ' (m)'
    lines = ['| law | beta_c (deg) | ' + ' | '.join(f'{v:g} m/s:{head}' for v in SWEEP_SPEEDS_MPS)
             + ' |', '|---|---|' + '---|' * len(SWEEP_SPEEDS_MPS)]
    index = {(r['law'], r['speed_mps'], r['direction_deg']): r for r in rows}
    for law in ('ilos', 'los'):
        for d in SWEEP_DIRECTIONS_DEG:
            cells = []
            for v in SWEEP_SPEEDS_MPS:
                r = index.get((law, v, d))
                value = None if r is None else r.get(key)
                text = '-' if value is None else f'{value:.1f}'
                cells.append(f"{text} / {r['thesis_m']:.1f}" if thesis and r is not None else text)
            lines.append(f'| {law.upper()} | {d:g} | ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines) + '\n'


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    mission = replace(dr_mission(args.first_dive_s, args.dive_s), pitch_abs_deg=args.pitch_deg)
    runs = sweep_runs()
    duration = args.duration_s
    if args.quick:
        runs = sweep_runs((0.2,), (90.0, 270.0))
        duration = 600.0
    if args.graph and args.runs:
        runs = [runs[int(i)] for i in args.runs.split(',')]
    args.out.mkdir(parents=True, exist_ok=True)
    cross, cpu = None, None
    t0 = time.monotonic()
    if args.graph:
        rows = run_graph(runs, args, mission, duration)
    else:
        res = run_sweep(runs, settings(args), mission, duration, workers=args.workers)
        rows, t, cross, cpu = res.rows, res.t, res.cross_true, res.cpu_s
        if args.truth_bound:
            bound = run_sweep(runs, replace(settings(args), navigation='truth'), mission, duration,
                              workers=args.workers)
            cpu += bound.cpu_s
            for r, b in zip(rows, bound.rows):
                r['truth_feedback_mean_abs_cross_track_m'] = b['mean_abs_cross_track_m']
    wall = time.monotonic() - t0
    for r in rows:
        r['thesis_m'] = thesis_value(r['law'], r['speed_mps'], r['direction_deg'])
        r['cross_current_mps'] = cross_current(r['speed_mps'], r['direction_deg'])
        r['below_target'] = (r['mean_abs_cross_track_m'] is not None
                             and r['mean_abs_cross_track_m'] < TARGET_M)
        if not args.graph:
            r['excess_over_target_m'] = max(0.0, r['mean_abs_cross_track_m'] - TARGET_M)
            r['why_above_target'] = None if r['below_target'] else miss_reason(r)
    worst = max(rows, key=lambda r: r['mean_abs_cross_track_m'] or math.inf)
    figures = []
    index = {(r['law'], r['speed_mps'], r['direction_deg']): r for r in rows}

    def grid(law, key):
        return np.array([[np.nan if (law, v, d) not in index or index[(law, v, d)].get(key) is None
                          else index[(law, v, d)][key] for v in SWEEP_SPEEDS_MPS]
                         for d in SWEEP_DIRECTIONS_DEG])

    thesis = {law: np.array([[thesis_value(law, v, d) for v in SWEEP_SPEEDS_MPS]
                             for d in SWEEP_DIRECTIONS_DEG]) for law in ('ilos', 'los')}
    labels = [f'{law.upper()} {d:g} deg' for law in ('ilos', 'los') for d in SWEEP_DIRECTIONS_DEG]
    speeds = [f'{v:g} m/s' for v in SWEEP_SPEEDS_MPS]
    for key, name, what in (('mean_abs_cross_track_m', 'table.png', 'whole run'),
                            ('mean_abs_cross_track_converged_m', 'table_converged.png',
                             'once converged')):
        figures.append(plots.value_table(
            np.vstack([grid(law, key) for law in ('ilos', 'los')]),
            np.vstack([thesis['ilos'], thesis['los']]), labels, speeds, args.out / name,
            f'mean |y_e| of the true position, {what} (m); thesis Table 4.1 in brackets; '
            f'green < {TARGET_M:g} m', TARGET_M))
    if cross is not None and not args.quick:
        for law in ('ilos', 'los'):
            g = grid(law, 'mean_abs_cross_track_m')
            values = {f'{law.upper()} {v:g} m/s': g[:, j] for j, v in enumerate(SWEEP_SPEEDS_MPS)}
            ref = {f'thesis {v:g} m/s': thesis[law][:, j] for j, v in enumerate(SWEEP_SPEEDS_MPS)}
            figures.append(plots.polar_sweep(np.array(SWEEP_DIRECTIONS_DEG), values,
                                             args.out / f'polar_{law}.png',
                                             f'{law.upper()}: mean |y_e| (m) vs current direction '
                                             f'(towards; path north)',
                                             reference=ref, r_max=60.0))
    if cross is not None:
        for v in sorted({x['speed_mps'] for x in rows}):
            sel = {f"{r['law'].upper()} {r['direction_deg']:g} deg": cross[:, i]
                   for i, r in enumerate(rows) if r['speed_mps'] == v}
            figures.append(plots.series(t, sel, args.out / f'cross_track_{v:g}mps.png',
                                        f'Cross-track error of the true position, {v:g} m/s current',
                                        'y_e (m)', ylim=(-200.0, 200.0)))
    md = ('Mean |y_e| of the true position over the whole run (thesis Table 4.1 beside it):\n\n'
          + table_markdown(rows))
    if any('mean_abs_cross_track_converged_m' in r for r in rows):
        md += ('\nMean |y_e| once converged (from the first time within 10 m of the path after '
               'the first GPS fix; - = never):\n\n'
               + table_markdown(rows, 'mean_abs_cross_track_converged_m', thesis=False))
    if not args.graph and not all(r['below_target'] for r in rows):
        md += (f'\nRuns at or above the {TARGET_M:g} m target of issue 5, by how much and why '
               '(from each run\'s own figures):\n\n' + misses_markdown(rows))
    (args.out / 'results.md').write_text(md)
    results = {
        'experiment': 'current_sweep', 'quick': args.quick, 'graph': args.graph, 'seed': args.seed,
        'settings': {'navigation': args.navigation, 'model': args.model or 'shipped',
                     'current_model': THESIS_CURRENT_MODEL,
                     'path_ne_m': SWEEP_PATH, 'start_ne_m': (0.0, 100.0), 'lookahead_m': LOOKAHEAD_M,
                     'ki': KI, 'acceptance_radius_m': mission.acceptance_radius_m,
                     'first_dive_max_s': mission.first_dive_max_s,
                     'max_submerged_s': mission.max_submerged_s, 'sensor_noise': True,
                     'pump_kg': args.pump_kg, 'pitch_deg': args.pitch_deg,
                     'workers': args.workers, 'truth_bound': args.truth_bound,
                     'time_limit_s': duration,
                     'metric': 'mean |y_e| of the true position from the start to the mission end'},
        'target_m': TARGET_M, 'all_below_target': all(r['below_target'] for r in rows),
        'worst_run': worst, 'runs': rows, 'figures': [Path(f).name for f in figures],
        'wall_s': wall, 'cpu_s_batches': cpu, 'load_average_1_5_15': os.getloadavg(),
        'cpus': os.cpu_count(), 'model_sha256': model_digest(args),
    }
    (args.out / 'results.json').write_text(json.dumps(results, indent=2))
    print(md)
    print(f"worst run {worst['law']} {worst['speed_mps']:g} m/s {worst['direction_deg']:g} deg: "
          f"{worst['mean_abs_cross_track_m']:.1f} m; all below {TARGET_M:g} m: "
          f"{results['all_below_target']}; wall {wall} s; wrote {args.out / 'results.json'}")
    return 0


if __name__ == '__main__':
    sys.exit(main())
