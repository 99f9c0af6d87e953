#!/usr/bin/env python3
"""Dead-reckoning comparison: Slocum vs RNN vs oracle at every surfacing of held-out missions.

    nice -n 10 .venv/bin/python scripts/experiments/dr_comparison/run.py --out runs/experiments/dr_comparison
    .venv/bin/python scripts/experiments/dr_comparison/run.py --out /tmp/drc --quick   # for tests

Held-out missions (own seeds; straight lines, squares, zig-zags, mixed programmes; 2-3
dive/climb cycles of 5-60 m between surfacings) in three realistic current classes unknown to
the navigation: constant, depth profile (shear), tidal (M2 ellipse). Sensor noise on. All
estimators run on the same sensor samples of the same flights: slocum (Algorithm 1), rnn (the
LSTM observers, --model or the shipped default), oracle (the true relative velocity: the floor
of velocity estimation), and slocum/rnn without current estimation. Writes results.json
(per-surfacing rows, summaries, the issue's targets) and errors_at_surfacing.png,
error_growth.png, surge_sway.png (Fig. 3.8-3.9), tracks.png to --out.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

METHOD_STYLE = {'slocum': ('Slocum (Alg. 1)', 'tab:red'), 'rnn': ('RNN (Alg. 2)', 'tab:blue'),
                'oracle': ('oracle (true v_r)', 'tab:green'),
                'slocum_no_current': ('Slocum, no current est.', 'salmon'),
                'rnn_no_current': ('RNN, no current est.', 'lightblue'),
                'rnn_trend': ('RNN, current + trend', 'tab:purple'),
                'rnn_auto': ('RNN, current model chosen', 'tab:orange')}


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--out', type=Path, default=Path('runs/experiments/dr_comparison'))
    p.add_argument('--model', type=Path, default=None, help="model file ('' / unset: the shipped one)")
    p.add_argument('--per-class', type=int, default=6, help='missions per current class')
    p.add_argument('--hours', type=float, default=3.0, help='duration of each mission (h)')
    p.add_argument('--seed', type=int, default=9000, help='seed of the held-out missions')
    p.add_argument('--quick', action='store_true',
                   help='one 25-min mission per class, one 5-30 m cycle per surfacing (tests)')
    p.add_argument('--quiet', action='store_true')
    return p.parse_args(argv)


def summaries(rows, methods):
    from glider_gnc.navigation.evaluation import summarise
    from glider_gnc.training.comparison import CURRENT_CLASSES, ratio_to_slocum
    later = [r for r in rows if r['dive'] > 0]
    out = {'all': summarise(rows, methods), 'after_first_dive': summarise(later, methods),
           'by_current': {c: summarise([r for r in rows if r['current'] == c], methods)
                          for c in CURRENT_CLASSES},
           'by_current_after_first_dive': {c: summarise([r for r in later if r['current'] == c], methods)
                                           for c in CURRENT_CLASSES},
           'by_pattern': {pt: summarise([r for r in rows if r['pattern'] == pt], methods)
                          for pt in sorted({r['pattern'] for r in rows})},
           'rnn_vs_slocum': ratio_to_slocum(rows, 'rnn'),
           'rnn_vs_slocum_after_first_dive': ratio_to_slocum(later, 'rnn'),
           'oracle_vs_slocum': ratio_to_slocum(rows, 'oracle')}
    return out


def targets(summary):
    def med(cls, after=False):
        key = 'by_current_after_first_dive' if after else 'by_current'
        s = summary[key][cls].get('rnn')
        return None if s is None else s['median_pct']
    ratio = summary['rnn_vs_slocum'].get('median_ratio')
    rows = {
        'rnn_error_at_most_half_of_slocum': {'value': ratio, 'target': 0.5, 'unit': 'median ratio'},
        'rnn_median_pct_constant': {'value': med('constant'), 'target': 2.0, 'unit': '%'},
        'rnn_median_pct_tidal': {'value': med('tidal'), 'target': 5.0, 'unit': '%'},
        'rnn_median_pct_profile': {'value': med('profile'), 'target': 5.0, 'unit': '%'},
    }
    for v in rows.values():
        v['met'] = v['value'] is not None and v['value'] <= v['target']
    return rows


def plot_all(out, rows, tracks, vels, grouped, methods):
    """The four figures; ``grouped``: the plans of each flown batch (same order as tracks)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from glider_gnc.training.comparison import CURRENT_CLASSES
    figs = []
    # 1. errors at surfacing, % of the distance since the last fix, per current class
    fig, axes = plt.subplots(1, len(CURRENT_CLASSES), figsize=(15, 4.5), sharey=True)
    for ax, cls in zip(axes, CURRENT_CLASSES):
        data = [[r[f'{m}_error_pct'] for r in rows if r['current'] == cls and f'{m}_error_pct' in r]
                for m in methods]
        ax.boxplot(data, showfliers=True)
        ax.set_xticks(range(1, len(methods) + 1))
        ax.set_xticklabels([METHOD_STYLE[m][0] for m in methods], rotation=30, ha='right')
        ax.set_yscale('log')
        ax.axhline(2.0 if cls == 'constant' else 5.0, color='k', ls=':', lw=1, label='target (RNN median)')
        ax.set_title(f'{cls} current ({len(data[0])} surfacings)')
        ax.grid(True, which='both', alpha=0.3)
    axes[0].set_ylabel('DR error at surfacing (% of distance since the last fix)')
    axes[0].legend()
    fig.tight_layout()
    figs.append(out / 'errors_at_surfacing.png')
    fig.savefig(figs[-1], dpi=110)
    plt.close(fig)
    # 2. error growth with the time since the last fix (median and quartiles over missions)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    since = np.concatenate([tr['since_fix'].ravel() for tr in tracks])
    edges = np.arange(0.0, since.max() + 300.0, 300.0)
    for m in methods:
        err = np.concatenate([np.linalg.norm(tr[m] - tr['truth_ne'], axis=2).ravel() for tr in tracks])
        centres, med, q1, q3 = [], [], [], []
        for lo, hi in zip(edges[:-1], edges[1:]):
            sel = (since >= lo) & (since < hi)
            if sel.sum() >= 5:
                centres.append(0.5 * (lo + hi) / 60.0)
                med.append(np.median(err[sel]))
                q1.append(np.percentile(err[sel], 25))
                q3.append(np.percentile(err[sel], 75))
        label, color = METHOD_STYLE[m]
        ax.plot(centres, med, color=color, label=label)
        ax.fill_between(centres, q1, q3, color=color, alpha=0.15)
    ax.set_xlabel('time since the last GPS fix (min)')
    ax.set_ylabel('horizontal DR error (m)')
    ax.set_title('Error growth while submerged (median, quartiles; all held-out missions)')
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    figs.append(out / 'error_growth.png')
    fig.savefig(figs[-1], dpi=110)
    plt.close(fig)
    # 3. surge / sway estimates against the truth (Fig. 3.8-3.9), first mission, 40 min
    v = vels[0]
    t = v['t']
    sel = (t >= t[0]) & (t <= t[0] + min(2400.0, t[-1] - t[0]))
    fig, axes = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
    for ax, k, name in ((axes[0], 0, 'surge u_r'), (axes[1], 1, 'sway v_r')):
        ax.plot(t[sel] / 60.0, v['true'][sel, 0, k], color='k', lw=1.2, label=f'true {name}')
        ax.plot(t[sel] / 60.0, v['rnn'][sel, 0, k], color='tab:blue', lw=0.9, label='RNN estimate')
        if k == 0:
            ax.plot(t[sel] / 60.0, v['slocum'][sel, 0, k], color='tab:red', lw=0.7, alpha=0.7,
                    label='Slocum (body-x of U, z_dot)')
        ax.set_ylabel(f'{name} (m/s)')
        ax.grid(True, alpha=0.3)
        ax.legend(loc='upper right')
    axes[1].set_xlabel('time (min)')
    axes[0].set_title(f'Velocity observers on held-out mission {grouped[0][0].name} (Fig. 3.8-3.9)')
    fig.tight_layout()
    figs.append(out / 'surge_sway.png')
    fig.savefig(figs[-1], dpi=110)
    plt.close(fig)
    # 4. tracks of the first mission of each batch
    fig, axes = plt.subplots(1, len(tracks), figsize=(6 * len(tracks), 5.5), squeeze=False)
    for ax, tr, p in zip(axes[0], tracks, [g[0] for g in grouped]):
        ax.plot(tr['truth_ne'][:, 0, 1], tr['truth_ne'][:, 0, 0], color='k', lw=1.5, label='truth')
        for m in methods:
            label, color = METHOD_STYLE[m]
            ax.plot(tr[m][:, 0, 1], tr[m][:, 0, 0], color=color, lw=0.9, label=label)
        ax.set_aspect('equal', 'datalim')
        ax.set_xlabel('east (m)')
        ax.set_ylabel('north (m)')
        ax.set_title(f'{p.name}: {p.pattern}, {dict(p.current)["type"]} current')
        ax.grid(True, alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    figs.append(out / 'tracks.png')
    fig.savefig(figs[-1], dpi=110)
    plt.close(fig)
    return figs


def main(argv=None) -> int:
    args = parse_args(argv)
    from glider_gnc.navigation import default_model_path, load_model
    from glider_gnc.training.comparison import EstimatorBank, evaluation_plans
    from glider_gnc.training.generation import batches_of
    from glider_gnc.training.progress import ProgressBar
    from glider_gnc.training.simulate import MissionBatch

    model_path = args.model if args.model else default_model_path()
    try:
        model = load_model(model_path)
    except (FileNotFoundError, ValueError) as exc:
        print(f'dr_comparison: {exc}', file=sys.stderr)
        return 2
    if args.quick:
        plans = evaluation_plans(1, 25.0 / 60.0, args.seed, depth_max_m=30.0, cycles=(1, 1))
    else:
        plans = evaluation_plans(args.per_class, args.hours, args.seed)
    hours = plans[0].duration_s / 3600.0
    started = time.monotonic()
    rows, tracks, vels, grouped = [], [], [], []
    batches = batches_of(plans, 24)
    bar = None if args.quiet else ProgressBar(int(hours * 3600 * len(batches)), 'simulated s')
    for b, idx in enumerate(batches):
        batch_plans = [plans[i] for i in idx]
        bank = EstimatorBank(batch_plans, model)
        base = b * hours * 3600
        MissionBatch(batch_plans, seed=args.seed + b).run(
            [bank], progress=(lambda t: bar.update(int(base + t), batch=f'{b + 1}/{len(batches)}')) if bar else None)
        rows += bank.surfacings.rows
        track, vel = bank.arrays()
        tracks.append(track)
        vels.append(vel)
        grouped.append(batch_plans)
    if bar:
        bar.close()
    methods = list(bank.estimators)
    summary = summaries(rows, methods)
    args.out.mkdir(parents=True, exist_ok=True)
    figures = plot_all(args.out, rows, tracks, vels, grouped, methods)
    results = {'experiment': 'dr_comparison', 'quick': args.quick, 'seed': args.seed,
               'model': str(model_path), 'model_training': model.training.get('test_rmse_mps', {}),
               'missions': [p.record() for g in grouped for p in g], 'methods': methods,
               'targets': targets(summary), 'summary': summary, 'surfacings': rows,
               'figures': [f.name for f in figures], 'wall_seconds': time.monotonic() - started}
    (args.out / 'results.json').write_text(json.dumps(results, indent=2))
    print(json.dumps({'targets': results['targets'], 'all': summary['all'],
                      'rnn_vs_slocum': summary['rnn_vs_slocum']}, indent=2))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
