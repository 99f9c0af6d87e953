#!/usr/bin/env python3
"""The performance benchmarks of issue 9: one table, each figure the median of several runs.

    nice -n 10 .venv/bin/python benchmarks/run.py [--quick] [--json OUT] [--only NAMES]

Items (NAMES for --only): plant (one glider RK4 step, 1000 gliders per vehicle-step; reuses
benchmarks/plant_step.py), mission (the default mission through the node graph with recording,
all nodes in one process and one process per node, via scripts/run_mission.py), floor (the
same graph with every node's work removed, benchmarks/graph_floor.py: the highest real-time
factor the graph's runtime allows here), sweep (the
42-run current sweep through the vectorised core), dr (one dead-reckoning LSTM step; dataset
generation in sim-hours per wall second; one training epoch on the default dataset), recorder
(messages per second written without loss), memory (a long mission: resident memory of every
process at the start and at the end of the ticking). A missed target says MISSED.

Wall-time figures depend on what else runs on the machine: the header gives the load average;
CPU times are in the JSON. ``--quick`` runs shorter missions and fewer repeats (minutes instead
of hours). The mission uses the LSTM dead reckoning when its model ships with glider_gnc, else
the Slocum baseline (said in the note).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))

import graph_floor  # noqa: E402
import machine  # noqa: E402
import mission_bench as mb  # noqa: E402
from table import format_table, median, row, sim_text  # noqa: E402

ITEMS = ('plant', 'mission', 'floor', 'sweep', 'dr', 'recorder', 'memory')


# --- items ------------------------------------------------------------------------------------
def bench_plant(quick: bool, work: Path) -> tuple[list[dict], dict]:
    import plant_step
    rows_in = plant_step.run(quick)
    rows = []
    for r in rows_in:
        if r['n'] == 1:
            rows.append(row(f'plant: 1 glider RK4 step ({r["actuators"]})', r['us_per_step'], 'us',
                            '<= 100 (one Otter Euler step)', r['us_per_step'] <= 100.0,
                            'process CPU time, median of repeats'))
        elif r['n'] == 1000:
            rows.append(row(f'plant: 1000 gliders ({r["actuators"]})', r['us_per_vehicle_step'],
                            'us/vehicle-step', '<= 3', r['us_per_vehicle_step'] <= 3.0, fmt='.2f'))
    return rows, {'plant_step': rows_in}


def bench_mission(quick: bool, work: Path) -> tuple[list[dict], dict]:
    duration = 600.0 if quick else 7200.0
    repeats = 3
    method = mb.navigation_method()
    config = mb.mission_config(work, duration, method)
    rows, raw = [], {}
    for layout, target in (('one', 300.0), ('per-node', 60.0)):
        runs = [mb.run_mission(config, layout, mb.unique_domain(10 * i + (layout == 'one')), work,
                               f'{layout}-{i}') for i in range(repeats)]
        raw[layout] = runs
        rtf = median([r['rtf'] for r in runs])
        label = 'all nodes in one process' if layout == 'one' else 'one process per node'
        note = (f'{sim_text(duration)} sim, {method} DR, recording on; wall {median([r["wall_s"] for r in runs]):.1f} s '
                f'(start-up {median([r.get("startup_s", 0.0) for r in runs]):.1f} s), '
                f'CPU {median([r["cpu_s"] for r in runs]):.0f} s')
        rows.append(row(f'mission, {label}: real-time factor', rtf, 'x', f'>= {target:g}', rtf >= target, note))
        ticking = [r['ticking_rtf'] for r in runs if 'ticking_rtf' in r]
        if ticking:
            rows.append(row(f'mission, {label}: rtf of the ticking alone', median(ticking), 'x',
                            note='from the clock start to the end, start-up excluded'))
        rows.append(row(f'mission, {label}: sim s per CPU s', median([r['sim_s'] / r['cpu_s'] for r in runs]),
                        'x', note='all processes of the run, start-up included (less sensitive to other jobs)'))
    return rows, raw


def bench_sweep(quick: bool, work: Path) -> tuple[list[dict], dict]:
    script = REPO / 'scripts' / 'experiments' / 'current_sweep' / 'run.py'
    if not script.is_file():
        return [row('current sweep, 42 runs: wall time', None, 's', '<= 60', None,
                    'scripts/experiments/current_sweep/run.py not there yet')], {}
    method = mb.navigation_method()
    args = [sys.executable, str(script), '--navigation', method] + (['--quick'] if quick else [])
    walls = []
    for i in range(1 if quick else 3):
        t0 = time.monotonic()
        proc = subprocess.run(args + ['--out', str(work / f'sweep-{i}')], capture_output=True, text=True,
                              cwd=REPO)
        if proc.returncode != 0:
            return [row('current sweep, 42 runs: wall time', None, 's', '<= 60', None,
                        f'the sweep failed: {proc.stderr.strip()[-300:]}')], {}
        walls.append(time.monotonic() - t0)
    wall = median(walls)
    if quick:
        return [row('current sweep (--quick: 4 runs of 600 s): wall time', wall, 's',
                    note=f'{method} DR; the 42-run figure needs the full benchmark')], {'walls': walls}
    return [row('current sweep, 42 runs: wall time', wall, 's', '<= 60', wall <= 60.0,
                f'{method} DR with sensor noise, whole script (plots included)')], {'walls': walls}


def bench_dr(quick: bool, work: Path) -> tuple[list[dict], dict]:
    import dr_bench
    rows, raw = [], {}
    step = dr_bench.lstm_step_us(quick)
    raw['lstm_step'] = step
    rows.append(row('DR: one LSTM step (surge + sway, N = 1)', step['us'], 'us', note=step['note']))
    gen = dr_bench.dataset_generation(quick, work)
    raw['generation'] = gen
    rows.append(row('DR: dataset generation', gen['sim_h_per_wall_s'], 'sim-h/wall-s',
                    note=gen['note'], fmt='.3f'))
    epoch = dr_bench.training_epoch(quick, work, gen['path'])
    raw['epoch'] = epoch
    rows.append(row('DR: one training epoch, default dataset', epoch['s'], 's', note=epoch['note']))
    return rows, raw


def bench_recorder(quick: bool, work: Path) -> tuple[list[dict], dict]:
    rows, raw = [], {}
    for layout, duration in (('one', 120.0 if quick else 600.0), ('per-node', 60.0 if quick else 300.0)):
        runs = []
        for i in range(3):
            out = work / f'recorder-{layout}-{i}'
            proc = subprocess.run([sys.executable, str(HERE / 'recorder_bench.py'), '--layout', layout,
                                   '--duration', str(duration), '--domain-id',
                                   str(mb.unique_domain(100 + 10 * i + (layout == 'one'))), '--out', str(out)],
                                  capture_output=True, text=True, env=mb.ros_env(), cwd=REPO)
            if proc.returncode != 0:
                raise RuntimeError(f'recorder benchmark failed: {proc.stderr[-800:]}')
            runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
        raw[layout] = runs
        lossless = all(r['lossless'] for r in runs)
        label = 'one process' if layout == 'one' else 'producer and recorder in two processes'
        rows.append(row(f'recorder throughput, {label}', median([r['messages_per_s'] for r in runs]),
                        'msg/s', 'no loss', lossless,
                        f'20 lockstep topics at 10 Hz + /clock + /tf, {duration:g} s sim, '
                        + ('every message in the bag' if lossless else 'LOST: ' + ', '.join(
                            t for r in runs for t in r['lost_topics']))))
    return rows, raw


def bench_memory(quick: bool, work: Path) -> tuple[list[dict], dict]:
    import memory_bench
    duration = 3600.0 if quick else 86400.0
    config = mb.mission_config(work, duration)
    rows, raw = [], {}
    for layout in (('one',) if quick else ('one', 'per-node')):
        run = mb.run_mission(config, layout, mb.unique_domain(200 + (layout == 'one')), work,
                             f'memory-{layout}', sample_rss_s=5.0)
        growth = memory_bench.growth(run)
        raw[layout] = {'run': {k: v for k, v in run.items() if k != 'rss_samples'}, 'growth': growth}
        worst = max(growth.values(), key=lambda g: g['growth_mb'])
        flat = all(memory_bench.is_flat(g) for g in growth.values())
        label = 'one process' if layout == 'one' else 'one process per node'
        rows.append(row(f'memory, {sim_text(duration)} sim, {label}: largest RSS growth', worst['growth_mb'],
                        'MB', 'flat', flat,
                        f'{worst["process"]}: {worst["start_mb"]:.0f} -> {worst["end_mb"]:.0f} MB '
                        f'over the ticking; {len(growth)} processes'))
    return rows, raw


BENCHES = {'plant': bench_plant, 'mission': bench_mission, 'floor': graph_floor.bench_floor,
           'sweep': bench_sweep, 'dr': bench_dr,
           'recorder': bench_recorder, 'memory': bench_memory}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--quick', action='store_true', help='shorter missions, fewer repeats')
    ap.add_argument('--json', type=Path, help='write rows, raw results and the machine here')
    ap.add_argument('--only', default=','.join(ITEMS), help=f'comma-separated subset of {ITEMS}')
    ap.add_argument('--keep', type=Path, default=None, help='keep bags and logs in this directory')
    args = ap.parse_args(argv)
    names = [n.strip() for n in args.only.split(',') if n.strip()]
    unknown = [n for n in names if n not in BENCHES]
    if unknown:
        print(f'error: --only {",".join(unknown)}: unknown; known: {",".join(ITEMS)}', file=sys.stderr)
        return 2
    info = machine.describe()
    rows, raw = [], {}
    with tempfile.TemporaryDirectory(prefix='glider-bench-') as tmp:
        work = args.keep or Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        for name in names:
            t0 = time.monotonic()
            print(f'[{name}] ...', file=sys.stderr, flush=True)
            try:
                item_rows, item_raw = BENCHES[name](args.quick, work)
            except Exception as exc:  # one broken item must not hide the others
                item_rows, item_raw = [row(f'{name}: failed', None, '', '', False, repr(exc)[:300])], {}
            rows += item_rows
            raw[name] = item_raw
            print(f'[{name}] {time.monotonic() - t0:.0f} s', file=sys.stderr, flush=True)
    info_end = machine.describe()
    info['load_average_end'] = info_end['load_average']
    print(format_table(rows, info, args.quick))
    if args.json:
        args.json.write_text(json.dumps({'machine': info, 'quick': args.quick, 'rows': rows, 'raw': raw},
                                        indent=2, default=str) + '\n')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
