"""How fast the default mission's node graph can run at all: its nodes' work taken out.

Every node of the default mission (glider + USV) runs as ``zero_cost_nodes.Zero_<node>``: the
same topics, rates, messages, subscriptions, lockstep barrier, delivery and recording as the
real graph, but each step replays its last output instead of computing (see
benchmarks/zero_cost_nodes.py). What is left is the runtime: rclpy, Fast DDS, the lockstep
machinery, encoding and the recorder. If this floor is below a node-graph target, no
optimisation of the nodes can reach that target with this graph.

    nice -n 5 .venv/bin/python benchmarks/graph_floor.py [--quick] [--json OUT]

Also item ``floor`` of benchmarks/run.py. The real graph is run beside it, same duration.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import machine  # noqa: E402
import mission_bench as mb  # noqa: E402
from table import format_table, median, row, sim_text  # noqa: E402

TARGETS = {'one': 300.0, 'per-node': 60.0}
LABELS = {'one': 'all nodes in one process', 'per-node': 'one process per node'}


def zero_cost_args(config: Path) -> tuple[str, ...]:
    """``--node NAME=zero_cost_nodes:Zero_NAME`` for every node of the mission but the recorder."""
    from glider_msgs_py import mission_config as mc
    cfg = mc.load(config)
    out: list[str] = []
    for name in mc.node_names(cfg, record=False):
        out += ['--node', f'{name}=zero_cost_nodes:Zero_{name}']
    return tuple(out)


def variants() -> list[tuple[str, str, bool, bool]]:
    """(tag, layout, zero_cost, record) of every measured graph."""
    return [('real-one', 'one', False, True), ('zero-one', 'one', True, True),
            ('zero-one-norec', 'one', True, False),
            ('real-per-node', 'per-node', False, True), ('zero-per-node', 'per-node', True, True)]


def run_variant(config: Path, tag: str, layout: str, zero: bool, record: bool, k: int,
                work: Path) -> dict:
    extra = zero_cost_args(config) if zero else ()
    return mb.run_mission(config, layout, mb.unique_domain(50 + 7 * k + len(tag)), work, f'{tag}-{k}',
                          extra_args=extra, record=record, pythonpath=str(HERE) if zero else '')


def marginal_rate(short: dict, long: dict) -> float:
    """Sim seconds per CPU second of the ticking alone: the difference of a short and a long
    run of the same graph (start-up, discovery and shut-down cancel out)."""
    return (long['sim_s'] - short['sim_s']) / max(long['cpu_s'] - short['cpu_s'], 1e-9)


def bench_floor(quick: bool, work: Path) -> tuple[list[dict], dict]:
    """Rows for benchmarks/run.py: the real graph and its floor, per layout. Each graph runs a
    short and a long mission; the CPU difference gives the cost of the ticking alone, and with
    the machine's cores the highest real-time factor that graph could reach here."""
    long_s = 600.0 if quick else 2400.0
    short_s = long_s / 4
    repeats = 1 if quick else 3
    cores = os.cpu_count() or 1
    configs = {d: mb.mission_config(work, d, mb.navigation_method()) for d in (short_s, long_s)}
    raw: dict[str, dict] = {}
    rows = []
    for tag, layout, zero, record in variants():
        runs = {f'{d:g}': [run_variant(configs[d], f'{tag}-{d:g}', layout, zero, record, k, work)
                          for k in range(repeats)] for d in (short_s, long_s)}
        short, long = runs[f'{short_s:g}'], runs[f'{long_s:g}']
        rate = median([marginal_rate(a, b) for a, b in zip(short, long)])
        ceiling = rate * (1 if layout == 'one' else cores)
        rtf = median([r.get('ticking_rtf', r['rtf']) for r in long])
        raw[tag] = {'runs': runs, 'sim_s_per_cpu_s_ticking': rate, 'ceiling_rtf': ceiling}
        what = ("floor (every node's work removed)" if zero else 'real nodes') + \
            ('' if record else ', recording off')
        target = TARGETS[layout]
        where = ('one core: the lockstep runs on one thread' if layout == 'one'
                 else f'{cores} cores, every process busy')
        rows.append(row(f'graph, {LABELS[layout]}, {what}: rtf of the ticking', rtf, 'x',
                        note=f'{sim_text(long_s)} sim; {rate:.0f} sim s per CPU s of ticking '
                             f'(runs of {sim_text(short_s)} and {sim_text(long_s)})'))
        judged = zero and record      # the targets are with recording on
        met = ceiling >= target if judged else None
        rows.append(row(f'graph, {LABELS[layout]}, {what}: ceiling on this machine', ceiling, 'x',
                        f'>= {target:g} reachable' if judged else '', met,
                        f'sim s per CPU s of ticking x {where}'))
    return rows, raw


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--quick', action='store_true', help='150 s and 600 s missions, one run each')
    ap.add_argument('--json', type=Path, default=None, help='write every raw figure here')
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix='graph-floor-') as tmp:
        rows, raw = bench_floor(args.quick, Path(tmp))
    info = machine.describe()
    print(format_table(rows, info, args.quick))
    if args.json:
        args.json.write_text(json.dumps({'machine': info, 'rows': rows, 'raw': raw}, indent=2) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
