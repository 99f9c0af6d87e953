#!/usr/bin/env python3
"""Run a glider (+ USV) mission through the ROS 2 node graph in lockstep sim time, recorded.

    scripts/run_mission.py                              # the built-in default mission
    scripts/run_mission.py --config my_mission.yaml --rtf 1
    scripts/run_mission.py --processes per-node --record runs/test1
    scripts/run_mission.py --ros-args --params-file my_gains.yaml   # override node parameters
    PYTHONPATH=my_dir scripts/run_mission.py --node guidance=my_guidance:MyGuidance   # your own node

Exit codes: 0 finished, 1 the run failed (a node died or stalled), 2 bad configuration,
130/143 interrupted by SIGINT/SIGTERM (the bag is complete up to that moment).
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DEFAULT_CONFIG = REPO / 'config' / 'default_mission.yaml'


def parse_args(argv: list[str]) -> tuple[argparse.Namespace, list[str]]:
    """Script options, and everything after --ros-args (passed to every node)."""
    ros_args: list[str] = []
    if '--ros-args' in argv:
        i = argv.index('--ros-args')
        argv, ros_args = argv[:i], argv[i + 1:]
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--config', type=Path, default=None, help='mission YAML (default: the built-in mission)')
    p.add_argument('--record', type=Path, default=None,
                   help='bag directory to create (default: a new folder under runs/)')
    p.add_argument('--no-record', action='store_true', help='run without the recorder')
    p.add_argument('--processes', choices=('one', 'per-node'), default='one',
                   help='all nodes in one process (fast, default) or one process per node')
    p.add_argument('--rtf', type=float, default=0.0,
                   help='real-time factor to pace the run at (0: as fast as possible)')
    p.add_argument('--duration', type=float, default=None, help='override duration_s of the mission')
    p.add_argument('--stall-timeout', type=float, default=20.0,
                   help='wall seconds without progress before the run fails (default 20)')
    p.add_argument('--domain-id', type=int, default=None, help='ROS_DOMAIN_ID (default: environment or 0)')
    p.add_argument('--network', action='store_true',
                   help='open DDS discovery beyond this machine (default: localhost only)')
    p.add_argument('--quiet', action='store_true', help='no progress bar')
    p.add_argument('--node', action='append', default=[], metavar='NAME=module:Class',
                   help='run node NAME of the mission with your own class (its module importable, '
                        'the node keeps its name and parameters; repeatable)')
    return p.parse_args(argv), ros_args


def main(argv: list[str] | None = None) -> int:
    """Validate, start, supervise, summarise; returns the exit code."""
    args, ros_args = parse_args(list(sys.argv[1:] if argv is None else argv))
    from glider_msgs_py import mission_config as mc

    if args.rtf < 0 or args.rtf != args.rtf:
        print(f'error: --rtf must be >= 0, got {args.rtf}', file=sys.stderr)
        return 2
    if args.domain_id is not None and not 0 <= args.domain_id <= 232:
        print(f'error: --domain-id {args.domain_id}: must be in 0..232', file=sys.stderr)
        return 2
    config_path = args.config or DEFAULT_CONFIG
    try:
        overrides = {'duration_s': args.duration} if args.duration is not None else None
        cfg = mc.load(config_path, overrides, extra_checks=_extra_checks())
    except mc.ConfigError as exc:
        print(f'configuration error in {config_path}:', file=sys.stderr)
        for line in exc.problems:
            print(f'  {line}', file=sys.stderr)
        return 2
    if ros_args and ros_args[-1] == '--params-file':
        print('error: --params-file (nothing): file does not exist', file=sys.stderr)
        return 2
    from glider_msgs_py.node_set import replace_nodes
    record = not args.no_record
    try:
        names = replace_nodes(mc.node_names(cfg, record=record), args.node)
    except ValueError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    problems = _preflight(cfg, args, ros_args, names)
    if problems:
        print('configuration error (nothing was started):', file=sys.stderr)
        for line in problems:
            print(f'  {line}', file=sys.stderr)
        return 2

    bag = None
    if record:
        bag = args.record or REPO / 'runs' / f'{time.strftime("%Y%m%d-%H%M%S")}-{config_path.stem}'
        if bag.exists():
            print(f'error: --record {bag}: exists already (choose a new directory)', file=sys.stderr)
            return 2
        bag.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix='glider-run-'))
    params = mc.node_parameters(cfg, bag_path=str(bag.resolve()) if bag else '', rtf=args.rtf,
                                stall_timeout_s=args.stall_timeout, record=record)
    params_file = work / 'params.yaml'
    params_file.write_text(mc.params_file_text(params))

    from glider_msgs_py.supervisor import run_node_set

    print(f'mission {config_path.name}: {len(names)} nodes ({args.processes} process'
          f'{"es" if args.processes == "per-node" else ""}), {cfg["duration_s"]:.0f} s sim time'
          f'{f" at {args.rtf:g}x" if args.rtf else ", as fast as possible"}'
          f'{f", recording to {bag}" if bag else ""}; ROS_DOMAIN_ID='
          f'{args.domain_id if args.domain_id is not None else os.environ.get("ROS_DOMAIN_ID", "0")}',
          file=sys.stderr)
    result = run_node_set(names, params_file, processes=args.processes, ros_args=ros_args,
                          network=args.network, domain_id=args.domain_id, log_dir=work / 'logs',
                          progress=not args.quiet)
    summary = {'config': str(config_path), 'processes': args.processes, 'nodes': names,
               'sim_s': result.sim_s, 'wall_s': round(result.wall_s, 3), 'rtf': round(result.rtf, 2),
               'exit_code': result.exit_code, 'error': result.error, 'interrupted': result.interrupted,
               'bag': str(bag) if bag else None}
    if bag is not None and bag.is_dir():
        _keep_run_files(bag, work, cfg)
        summary['messages'] = _bag_counts(bag)
        (bag / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n')
    shutil.rmtree(work, ignore_errors=True)
    _print_summary(summary)
    return result.exit_code


def _preflight(cfg: dict, args: argparse.Namespace, ros_args: list[str],
               node_specs: list[str]) -> list[str]:
    """Parameter files and every node's parameters (each node of ``node_specs`` built once),
    checked before anything starts."""
    from glider_msgs_py import mission_config as mc
    from glider_msgs_py import preflight
    from glider_msgs_py.env import apply_ros_env
    from glider_msgs_py.topics import CLOCK

    names = mc.node_names(cfg, record=True)
    problems = [line for f in preflight.params_files(ros_args)
                for line in preflight.params_file_problems(f, [*names, CLOCK])]
    if problems:
        return problems
    apply_ros_env(network=args.network, domain_id=args.domain_id)
    with tempfile.TemporaryDirectory(prefix='glider-preflight-') as tmp:
        generated = Path(tmp) / 'params.yaml'
        generated.write_text(mc.params_file_text(mc.node_parameters(cfg, record=False)))
        return preflight.construction_problems(
            node_specs, ['--ros-args', '--params-file', str(generated), *ros_args],
            int(os.environ.get('ROS_DOMAIN_ID', '0')))


def _extra_checks() -> list:
    """Model-specific checks of other packages (the current model's own keys)."""
    from glider_msgs_py.preflight import tick_problems

    checks = [lambda cfg: tick_problems(cfg['step_s'])]
    try:
        from glider_sim.currents import config_problems
    except ImportError:
        return checks
    return checks + [lambda cfg: config_problems(cfg['current'], path='current')]


def _keep_run_files(bag: Path, work: Path, cfg: dict) -> None:
    import yaml
    shutil.copy(work / 'params.yaml', bag / 'params.yaml')
    (bag / 'mission.yaml').write_text(yaml.safe_dump(cfg, sort_keys=False))
    if (work / 'logs').is_dir():
        shutil.copytree(work / 'logs', bag / 'logs', dirs_exist_ok=True)


def _bag_counts(bag: Path) -> dict[str, int]:
    import yaml
    meta = bag / 'metadata.yaml'
    if not meta.is_file():
        return {}
    info = yaml.safe_load(meta.read_text())['rosbag2_bagfile_information']
    return {t['topic_metadata']['name']: t['message_count'] for t in info['topics_with_message_count']}


def _print_summary(s: dict) -> None:
    status = 'finished' if s['exit_code'] == 0 else (
        f'interrupted by {s["interrupted"]}' if s['interrupted'] else 'FAILED')
    print(f'\nrun {status}: {s["sim_s"]:.1f} s sim in {s["wall_s"]:.1f} s wall ({s["rtf"]:.1f}x real time)',
          file=sys.stderr)
    if s.get('error'):
        print(f'error: {s["error"]}', file=sys.stderr)
    if s.get('bag'):
        counts = s.get('messages') or {}
        print(f'bag: {s["bag"]}  ({len(counts)} topics, {sum(counts.values())} messages)', file=sys.stderr)


if __name__ == '__main__':
    sys.exit(main())
