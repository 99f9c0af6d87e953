#!/usr/bin/env python3
"""USV tracking experiment (thesis ch. 5, paper L2158-L2164): an Otter follows a Seawing glider.

    scripts/experiments/usv_tracking/run.py --out runs/usv_tracking          # 1 h per case
    scripts/experiments/usv_tracking/run.py --out /tmp/usv --quick           # 10 min, for tests

Case 1: the glider spirals (rolling mass held at its stop, dive/climb cycles between 5 and 60 m
by the buoyancy pump, +/-0.3 kg, moving mass 0.43/0.37 m). Case 2: the same cycles wings-level:
a saw-tooth along a straight line. Glider start (0, 0, heading 0); ocean current 0.15 m/s
towards east (beta_c = pi/2); Otter start case 1 (0, -30 m, 0), case 2 (-100, -35 m, -pi/2);
CB guidance U_a = 0.5 m/s, Lambda = 10 m, LOS lambda = 5 m. For each case three trackers run on
the same glider: intercept with the thesis' LOS decomposition, intercept with the direct
decomposition, and stand-off (radius 150 m); ``--standoff-radii`` adds stand-off runs with
other radii (the energy / fix-quality trade-off, ``standoff_tradeoff`` in results.json and
``standoff_tradeoff.png``). The USV knows the glider only through its acoustic fixes. The
glider is glider_sim's GliderBatch; the USV side is usv_tracker's UsvChain (the cores and
schedule of the six USV nodes, tested equal to the node graph).

Writes ``results.json`` (settings, per-run figures, the issue's targets met or not) and PNG
plots (tracks, range, energy, estimator error, control) into ``--out``.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from glider_sim.currents import ConstantCurrent
from glider_sim.plant import GliderBatch
from glider_sim.seawing import SeawingParams
from usv_tracker.cb_tracker import TrackerParams
from usv_tracker.standoff import StandoffParams
from usv_tracker.tracking_metrics import energy_j, estimator_error, range_statistics, share_in_range
from usv_tracker.usv_chain import ChainParams, UsvChain

CURRENT_SPEED_MPS = 0.15
CURRENT_DIRECTION_DEG = 90.0
DEPTH_BAND_M = (5.0, 60.0)
PUMP_KG = 0.3
SHIFTER_DIVE_M, SHIFTER_CLIMB_M = 0.43, 0.37
INTERCEPT_RADIUS_M = 20.0
ENERGY_SAVING_TARGET = 0.40

CASES = {
    'case1_spiral': {'roller_rad': math.pi / 2, 'usv_start': (0.0, -30.0, 0.0),
                     'title': 'Case 1: vertical spiral'},
    'case2_sawtooth': {'roller_rad': 0.0, 'usv_start': (-100.0, -35.0, -math.pi / 2),
                       'title': 'Case 2: saw-tooth, straight line'},
}
MODES = {
    'intercept_los': TrackerParams(mode='intercept', decomposition='los'),
    'intercept_direct': TrackerParams(mode='intercept', decomposition='direct'),
    'standoff': TrackerParams(mode='standoff', decomposition='los'),
}


class GliderProgram:
    """Open-loop glider inputs: roller held, pump and shifter switched at the depth band."""

    def __init__(self, roller_rad: np.ndarray) -> None:
        self.roller = np.asarray(roller_rad, dtype=float)
        self.diving = np.ones(self.roller.shape[0], dtype=bool)

    def command(self, depth: np.ndarray) -> np.ndarray:
        self.diving = np.where(self.diving, depth < DEPTH_BAND_M[1], depth < DEPTH_BAND_M[0])
        return np.stack([np.where(self.diving, SHIFTER_DIVE_M, SHIFTER_CLIMB_M), self.roller,
                         np.where(self.diving, PUMP_KG, -PUMP_KG)], axis=1)


def standoff_modes(radii_m) -> dict[str, TrackerParams]:
    """Extra stand-off trackers 'standoff_<R>m' with radius R (m), the other settings default."""
    base = MODES['standoff']
    return {f'standoff_{r:g}m': TrackerParams(mode='standoff', decomposition=base.decomposition,
                                              standoff=StandoffParams(radius_m=float(r)))
            for r in radii_m}


def simulate(duration_s: float, seed: int, extra_modes: dict | None = None) -> dict:
    """Run both cases and all trackers (MODES and ``extra_modes``); returns the 1 Hz logs and
    the 10 Hz energies."""
    modes = {**MODES, **(extra_modes or {})}
    case_names, mode_names = list(CASES), list(modes)
    runs = [(c, m) for c in case_names for m in mode_names]
    glider_of_run = np.array([case_names.index(c) for c, _ in runs])
    current = ConstantCurrent(CURRENT_SPEED_MPS, CURRENT_DIRECTION_DEG)
    glider = GliderBatch(len(case_names), SeawingParams(), 0.1, current)
    program = GliderProgram(np.array([CASES[c]['roller_rad'] for c in case_names]))
    start = np.array([CASES[c]['usv_start'] for c, _ in runs])
    params = ChainParams()
    chain = UsvChain(params, start[:, 0], start[:, 1], start[:, 2], seed=seed, current=current,
                     trackers=[modes[m] for _, m in runs])
    tick_ns = chain.tick_ns
    steps = int(round(duration_s / params.tick_s))
    log: dict[str, list] = {k: [] for k in ('t', 'glider', 'usv', 'heading', 'estimate', 'tracking',
                                            'surge', 'surge_ref', 'heading_ref', 'energy')}
    energy = np.zeros(len(runs))
    power_prev = None
    for k in range(steps + 1):
        t_ns = k * tick_ns
        if k:
            glider.step(program.command(glider.depth))
        g = glider.eta[:, :3][glider_of_run]
        chain.step(t_ns, g)
        power = chain.shaft_power_w()
        if power_prev is not None:
            energy += 0.5 * (power + power_prev) * params.tick_s
        power_prev = power
        if k % 10 == 0:
            log['t'].append(t_ns / 1e9)
            log['glider'].append(g.copy())
            log['usv'].append(chain.x[:, :2].copy())
            log['heading'].append(chain.x[:, 2].copy())
            log['estimate'].append(chain.estimator.x[:, :2].copy())
            log['tracking'].append(chain.estimator.initialised.copy())
            log['surge'].append(chain.nav_solution.velocity_body[:, 0].copy())
            log['surge_ref'].append(chain.reference.surge.copy())
            log['heading_ref'].append(chain.reference.heading.copy())
            log['energy'].append(energy.copy())
    out = {k: np.array(v) for k, v in log.items()}
    out['runs'] = runs
    out['modes'] = modes
    out['params'] = params
    return out


def evaluate(log: dict) -> dict:
    """Per-run figures and the issue's targets."""
    t = log['t']
    params: ChainParams = log['params']
    max_range = params.acoustic.max_range_m
    depth_below_antenna = log['glider'][:, :, 2] - params.acoustic.antenna_depth_m
    horizontal = np.hypot(*(log['glider'][:, :, :2] - log['usv']).transpose(2, 0, 1))
    slant = np.hypot(horizontal, depth_below_antenna)
    results: dict[str, dict] = {}
    for i, (case, mode) in enumerate(log['runs']):
        tracker = log['modes'][mode]
        radius = INTERCEPT_RADIUS_M if tracker.mode == 'intercept' else tracker.standoff.radius_m
        stats = range_statistics(t, horizontal[:, i], radius)
        k = 0 if stats['convergence_s'] is None else int(np.searchsorted(t, stats['convergence_s']))
        est = estimator_error(log['estimate'][:, i], log['glider'][:, i, :2], log['tracking'][:, i])
        results[f'{case}/{mode}'] = {
            'case': case, 'mode': tracker.mode, 'decomposition': tracker.decomposition,
            'range_radius_m': radius, **{f'range_{k_}': v for k_, v in stats.items()},
            'share_in_acoustic_range': share_in_range(slant[:, i], max_range),
            'max_slant_range_after_convergence_m': float(slant[k:, i].max()),
            'estimator_error_rms_m': est['rms_m'], 'estimator_error_p95_m': est['p95_m'],
            'propeller_energy_kj': float(log['energy'][-1, i] / 1e3),
            'mean_propeller_power_w': float(log['energy'][-1, i] / max(t[-1], 1e-9)),
        }
    targets = []
    for case in CASES:
        icpt = results[f'{case}/intercept_los']
        share = icpt['range_share_within_radius']
        targets.append({'target': f'{case}: intercept (LOS) range <= 20 m for >= 95 % of the time '
                                  'after convergence', 'measured': share,
                        'met': share is not None and share >= 0.95})
        so = results[f'{case}/standoff']
        inside = so['range_convergence_s'] is not None and so['max_slant_range_after_convergence_m'] <= max_range
        targets.append({'target': f'{case}: stand-off never outside the acoustic range '
                                  f'({max_range:.0f} m) after convergence',
                        'measured': so['max_slant_range_after_convergence_m'], 'met': bool(inside)})
        saving = 1.0 - so['propeller_energy_kj'] / icpt['propeller_energy_kj']
        so['energy_saving_vs_intercept_los'] = saving
        targets.append({'target': f'{case}: stand-off uses >= 40 % less propeller energy than '
                                  'intercept', 'measured': saving, 'met': saving >= ENERGY_SAVING_TARGET})
    return {'runs': results, 'targets': targets, 'standoff_tradeoff': standoff_tradeoff(results)}


def standoff_tradeoff(results: dict) -> list[dict]:
    """Per case and stand-off radius: energy saving against intercept (LOS), the estimate's
    error (what the recorded trajectory is worth) and the largest slant range after convergence."""
    rows = []
    for name, r in results.items():
        if r['mode'] != 'standoff':
            continue
        icpt = results[f"{r['case']}/intercept_los"]['propeller_energy_kj']
        rows.append({'case': r['case'], 'radius_m': r['range_radius_m'],
                     'energy_kj': r['propeller_energy_kj'],
                     'energy_saving_vs_intercept_los': 1.0 - r['propeller_energy_kj'] / icpt,
                     'estimator_error_rms_m': r['estimator_error_rms_m'],
                     'estimator_error_p95_m': r['estimator_error_p95_m'],
                     'max_slant_range_after_convergence_m': r['max_slant_range_after_convergence_m'],
                     'share_in_acoustic_range': r['share_in_acoustic_range']})
    return sorted(rows, key=lambda x: (x['case'], x['radius_m']))


def plot(log: dict, out: Path, tradeoff: list[dict] | None = None) -> list[str]:
    """The PNGs of the experiment; returns their file names."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    t = log['t']
    runs = log['runs']
    colors = {'intercept_los': 'tab:blue', 'intercept_direct': 'tab:green', 'standoff': 'tab:red'}
    files = []

    def cols(case):
        # the figures show the three trackers of the issue; the radius variants get their own
        return [(i, m) for i, (c, m) in enumerate(runs) if c == case and m in colors]

    fig, axes = plt.subplots(1, 2, figsize=(13, 6))
    for ax, case in zip(axes, CASES):
        i0 = cols(case)[0][0]
        ax.plot(log['glider'][:, i0, 1], log['glider'][:, i0, 0], 'k-', lw=2, label='glider (truth)')
        for i, m in cols(case):
            ax.plot(log['usv'][:, i, 1], log['usv'][:, i, 0], color=colors[m], lw=1, label=f'USV {m}')
            ax.plot(log['usv'][0, i, 1], log['usv'][0, i, 0], 'o', color=colors[m])
        ax.set_title(CASES[case]['title'])
        ax.set_xlabel('east (m)')
        ax.set_ylabel('north (m)')
        ax.axis('equal')
        ax.grid(True)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / 'tracks.png', dpi=110)
    files.append('tracks.png')
    plt.close(fig)

    horizontal = np.hypot(*(log['glider'][:, :, :2] - log['usv']).transpose(2, 0, 1))
    fig, axes = plt.subplots(2, 1, figsize=(11, 7), sharex=True)
    for ax, case in zip(axes, CASES):
        for i, m in cols(case):
            ax.plot(t, horizontal[:, i], color=colors[m], lw=1, label=m)
        ax.axhline(INTERCEPT_RADIUS_M, color='k', ls='--', lw=0.8, label='20 m')
        ax.axhline(log['params'].acoustic.max_range_m, color='gray', ls=':', lw=0.8, label='acoustic max range')
        ax.set_yscale('log')
        ax.set_ylabel('horizontal range (m)')
        ax.set_title(CASES[case]['title'])
        ax.grid(True, which='both', alpha=0.3)
        ax.legend(fontsize=8, loc='upper right')
    axes[-1].set_xlabel('time (s)')
    fig.tight_layout()
    fig.savefig(out / 'range.png', dpi=110)
    files.append('range.png')
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for ax, case in zip(axes, CASES):
        for i, m in cols(case):
            ax.plot(t, log['energy'][:, i] / 1e3, color=colors[m], label=m)
        ax.set_title(CASES[case]['title'])
        ax.set_xlabel('time (s)')
        ax.set_ylabel('propeller energy (kJ)')
        ax.grid(True)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / 'energy.png', dpi=110)
    files.append('energy.png')
    plt.close(fig)

    err = np.hypot(*(log['estimate'] - log['glider'][:, :, :2]).transpose(2, 0, 1))
    err = np.where(log['tracking'], err, np.nan)
    fig, axes = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
    for ax, case in zip(axes, CASES):
        for i, m in cols(case):
            ax.plot(t, err[:, i], color=colors[m], lw=0.8, label=m)
        ax.set_ylabel('estimate error (m)')
        ax.set_title(CASES[case]['title'] + ': Kalman estimate of the glider from acoustic fixes')
        ax.grid(True)
        ax.legend(fontsize=8)
    axes[-1].set_xlabel('time (s)')
    fig.tight_layout()
    fig.savefig(out / 'estimator_error.png', dpi=110)
    files.append('estimator_error.png')
    plt.close(fig)

    fig, axes = plt.subplots(2, 2, figsize=(13, 7), sharex=True)
    for col, case in enumerate(CASES):
        i = [j for j, m in cols(case) if m == 'intercept_los'][0]
        axes[0, col].plot(t, log['surge_ref'][:, i], 'k--', lw=1, label='surge reference')
        axes[0, col].plot(t, log['surge'][:, i], color='tab:blue', lw=1, label='surge (nav)')
        axes[0, col].set_ylabel('surge (m/s)')
        axes[0, col].set_title(CASES[case]['title'] + ', intercept (LOS)')
        axes[1, col].plot(t, np.degrees(np.unwrap(log['heading_ref'][:, i])), 'k--', lw=1, label='heading reference')
        axes[1, col].plot(t, np.degrees(np.unwrap(log['heading'][:, i])), color='tab:blue', lw=1, label='heading')
        axes[1, col].set_ylabel('heading (deg)')
        axes[1, col].set_xlabel('time (s)')
        for ax in axes[:, col]:
            ax.grid(True)
            ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / 'control.png', dpi=110)
    files.append('control.png')
    plt.close(fig)
    if tradeoff and len({r['radius_m'] for r in tradeoff}) > 1:
        files.append(plot_tradeoff(tradeoff, out, plt))
    return files


def plot_tradeoff(tradeoff: list[dict], out: Path, plt) -> str:
    """standoff_tradeoff.png: energy saving and estimate error against the stand-off radius."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for case, style in zip(CASES, ('o-', 's-')):
        rows = [r for r in tradeoff if r['case'] == case]
        radius = [r['radius_m'] for r in rows]
        axes[0].plot(radius, [100.0 * r['energy_saving_vs_intercept_los'] for r in rows], style,
                     label=CASES[case]['title'])
        axes[1].plot(radius, [r['estimator_error_rms_m'] for r in rows], style,
                     label=CASES[case]['title'] + ' (RMS)')
    axes[0].axhline(100.0 * ENERGY_SAVING_TARGET, color='k', ls='--', lw=0.8, label='target 40 %')
    axes[0].set_ylabel('energy saving vs intercept (%)')
    axes[1].set_ylabel('estimate error of the glider (m)')
    for ax in axes:
        ax.set_xlabel('stand-off radius (m)')
        ax.grid(True)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / 'standoff_tradeoff.png', dpi=110)
    plt.close(fig)
    return 'standoff_tradeoff.png'


def settings(duration_s: float, seed: int) -> dict:
    p = ChainParams()
    return {
        'duration_s': duration_s, 'seed': seed, 'tick_s': p.tick_s,
        'current': {'speed_mps': CURRENT_SPEED_MPS, 'direction_deg': CURRENT_DIRECTION_DEG},
        'glider': {'depth_band_m': list(DEPTH_BAND_M), 'pump_kg': PUMP_KG,
                   'shifter_dive_climb_m': [SHIFTER_DIVE_M, SHIFTER_CLIMB_M],
                   'start_ned_heading': [0.0, 0.0, 0.0, 0.0],
                   'roller_rad': {c: CASES[c]['roller_rad'] for c in CASES}},
        'usv_start_ned_heading': {c: list(CASES[c]['usv_start']) for c in CASES},
        'cb': asdict(p.tracker.cb), 'standoff': asdict(p.tracker.standoff),
        'acoustic': asdict(p.acoustic), 'estimator': asdict(p.estimator),
        'rates_hz': asdict(p.rates),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--out', type=Path, required=True, help='directory for results.json and the PNGs')
    ap.add_argument('--quick', action='store_true', help='600 s per case instead of 3600 s')
    ap.add_argument('--duration', type=float, default=None, help='sim time per case (s)')
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--standoff-radii', default='',
                    help='comma-separated extra stand-off radii (m) to fly beside the default, '
                         'e.g. 100,200,250,270: the energy / fix-quality trade-off')
    args = ap.parse_args(argv)
    try:
        radii = [float(x) for x in args.standoff_radii.split(',') if x.strip()]
        extra = standoff_modes(radii)
    except ValueError as exc:
        print(f'error: --standoff-radii {args.standoff_radii!r}: {exc}', file=sys.stderr)
        return 2
    duration = args.duration if args.duration is not None else (600.0 if args.quick else 3600.0)
    if not duration > 0:
        print(f'error: --duration must be > 0, got {duration}', file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    wall = time.monotonic()
    log = simulate(duration, args.seed, extra)
    result = {'settings': settings(duration, args.seed), **evaluate(log)}
    result['plots'] = plot(log, args.out, result['standoff_tradeoff'])
    result['wall_time_s'] = round(time.monotonic() - wall, 1)
    (args.out / 'results.json').write_text(json.dumps(result, indent=2))
    for name, r in result['runs'].items():
        print(f"{name:32s} conv {r['range_convergence_s']} s  p50 {r['range_p50_m']}  "
              f"p95 {r['range_p95_m']}  max {r['range_max_m']}  E {r['propeller_energy_kj']:.1f} kJ  "
              f"est rms {r['estimator_error_rms_m']}")
    for r in result['standoff_tradeoff']:
        print(f"stand-off {r['case']:15s} R {r['radius_m']:5.0f} m  saving "
              f"{100 * r['energy_saving_vs_intercept_los']:5.1f} %  estimate rms "
              f"{r['estimator_error_rms_m']:.1f} m  max slant {r['max_slant_range_after_convergence_m']:.0f} m")
    for tgt in result['targets']:
        print(('MET     ' if tgt['met'] else 'NOT MET ') + f"{tgt['target']}: {tgt['measured']}")
    print(f'wrote {args.out / "results.json"} and {len(result["plots"])} plots')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
