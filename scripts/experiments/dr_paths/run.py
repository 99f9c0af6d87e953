#!/usr/bin/env python3
"""Path following on dead reckoning (thesis simulation case 2, L1101, Fig. 4.6-4.7).

    scripts/experiments/dr_paths/run.py --out runs/experiments/dr_paths
    scripts/experiments/dr_paths/run.py --out /tmp/dr_paths --quick      # 600 s, for tests
    scripts/experiments/dr_paths/run.py --navigation slocum              # the baseline DR

Two gliders in one batch: the straight path (0, 0) -> (3000, 0) m from (0, 100 m) heading 0,
and a zig-zag (0, 0) -> (600, 300) -> (1200, -300) -> (1800, 300) -> (2400, 0) m from the
origin; current 0.15 m/s towards pi/2 (unknown to the navigation, which estimates it from the
surfacings), ILOS with Lambda = 15 m, k_i = 0.05, sensor noise on, guidance on the dead-
reckoning estimate (``--navigation``: rnn, the learned observers, by default). The glider
surfaces for GPS when the estimate reaches a waypoint (R = 50 m) and otherwise after a 300 s
first dive and then every 1200 s submerged (glider_gnc.mission_sim.thesis_cases). Figures per
path: surfacings, mean/max |y_e| of the true position (until the mission ends), DR error at
each surfacing fix. Writes results.json and PNGs into --out.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from glider_gnc.guidance.metrics import mean_abs
from glider_gnc.guidance.mission import MissionState
from glider_gnc.mission_sim import plots, simulate
from glider_gnc.mission_sim.thesis_cases import (CASE_CURRENT, DIVE_S, FIRST_DIVE_S, STRAIGHT,
                                                 THESIS_CURRENT_MODEL,
                                                 ZIGZAG, case2, dr_mission)

NAMES = ('straight', 'zigzag')
THESIS_SURFACINGS = {'straight': 3, 'zigzag': 5}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--out', type=Path, default=Path('runs/experiments/dr_paths'))
    ap.add_argument('--quick', action='store_true', help='600 s of flight, for the test suite')
    ap.add_argument('--navigation', default='rnn', choices=('rnn', 'slocum', 'oracle', 'truth'))
    ap.add_argument('--model', default='', help='LSTM model file (default: the shipped one)')
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--first-dive-s', type=float, default=FIRST_DIVE_S)
    ap.add_argument('--dive-s', type=float, default=DIVE_S, help='maximum time submerged per dive')
    ap.add_argument('--duration-s', type=float, default=16000.0)
    args = ap.parse_args(argv)
    duration = 600.0 if args.quick else args.duration_s
    mission = dr_mission(args.first_dive_s, args.dive_s)
    log = simulate(case2(args.navigation, seed=args.seed, mission=mission,
                         model_path=args.model), duration)
    following = log.state != int(MissionState.DONE)
    runs = {}
    for i, name in enumerate(NAMES):
        fixes = [f for f in log.fixes if f['glider'] == i]
        m = following[:, i]
        runs[name] = {
            'surfacings': int(log.surfacings()[i]),
            'thesis_surfacings': THESIS_SURFACINGS[name],
            'finished': bool(log.done()[i]),
            'mission_time_s': float(log.t[m][-1]) if m.any() else 0.0,
            'mean_abs_cross_track_m': float(mean_abs(log.cross_true[:, i], m)),
            'max_abs_cross_track_m': float(np.max(np.abs(log.cross_true[m, i]), initial=0.0)),
            'mean_abs_cross_track_estimate_m': float(mean_abs(log.cross_nav[:, i], m)),
            'dr_error_at_fixes_m': [round(f['error_m'], 2) for f in fixes],
            'dr_error_mean_m': float(np.mean([f['error_m'] for f in fixes])) if fixes else None,
        }
    args.out.mkdir(parents=True, exist_ok=True)
    figures = []
    for i, name in enumerate(NAMES):
        figures.append(plots.tracks(log, [i], [f'{name} ({args.navigation} DR)'],
                                    args.out / f'{name}_tracks.png',
                                    f'Case 2: {name} path on dead reckoning', show_nav=True))
    figures.append(plots.cross_track(log, range(2), list(NAMES), args.out / 'cross_track.png',
                                     'Case 2: cross-track error of the true position',
                                     estimate=True))
    figures.append(plots.depth_profile(log, range(2), list(NAMES), args.out / 'depth.png',
                                       'Case 2: depth (dives and surfacings)'))
    results = {
        'experiment': 'dr_paths', 'quick': args.quick, 'seed': args.seed,
        'settings': {'navigation': args.navigation, 'model': args.model or 'shipped',
                     'current_model': THESIS_CURRENT_MODEL,
                     'current': CASE_CURRENT, 'straight_path_ne_m': STRAIGHT,
                     'straight_start_ne_m': (0.0, 100.0), 'zigzag_path_ne_m': ZIGZAG,
                     'law': 'ilos', 'lookahead_m': 15.0, 'ki': 0.05,
                     'acceptance_radius_m': mission.acceptance_radius_m,
                     'first_dive_max_s': mission.first_dive_max_s,
                     'max_submerged_s': mission.max_submerged_s, 'sensor_noise': True,
                     'duration_limit_s': duration},
        'runs': runs, 'figures': [Path(f).name for f in figures], 'wall_s': log.wall_s,
    }
    (args.out / 'results.json').write_text(json.dumps(results, indent=2))
    for name, r in runs.items():
        print(f"{name:8s}: {r['surfacings']} surfacings (thesis {r['thesis_surfacings']}), "
              f"mean |y_e| {r['mean_abs_cross_track_m']:.1f} m, max {r['max_abs_cross_track_m']:.1f} m, "
              f"DR error at fixes {r['dr_error_at_fixes_m']} m")
    print(f'wrote {args.out / "results.json"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
