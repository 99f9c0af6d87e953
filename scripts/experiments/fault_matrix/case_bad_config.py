"""Behaviour 1, bad input before start: bad mission files, options and parameter files.

Each case goes through ``scripts/run_mission.py`` (``main`` in this process, the supervisor
replaced by a trap that records a start) and must give exit code 2, one message naming the key
path or the file, no start and no bag directory. The cases: the schema table of
tests/test_mission_config.py (``BAD``) and ``MORE`` here (files, options, parameter files,
model files, the lockstep tick).
"""
from __future__ import annotations

import contextlib
import io
import sys
from pathlib import Path

import yaml

from fm_runner import REPO, merge
from fm_table import Row

sys.path.insert(0, str(REPO / 'tests'))
sys.path.insert(0, str(REPO / 'scripts'))
from test_mission_config import BAD  # noqa: E402

GROUP = '1 bad input before start'
SLOCUM = {'glider': {'navigation': {'method': 'slocum'}}, 'duration_s': 10.0}

# (id, mission patch or file text, extra run-script arguments, parameter file, expected text)
MORE = [
    ('yaml syntax', 'seed: 1\nglider: {waypoints: [[0, 0], [1, 2]\n', [], None, 'not valid YAML (line'),
    ('not a mapping', '- 1\n- 2\n', [], None, 'mission: must be a mapping'),
    ('no such file', None, ['--config', '{tmp}/missing.yaml'], None, 'cannot read the mission file'),
    ('model file not a model', {'glider': {'navigation': {'method': 'rnn', 'model': '{tmp}/garbage.npz'}}},
     [], None, 'is not a dead-reckoning model file'),
    ('tick does not divide the rates', {'step_s': 0.3}, [], None, 'step_s: 0.3 s does not divide'),
    ('current model key', {'current': {'type': 'tidal', 'period_h': -1}}, [], None, 'current: tidal current'),
    ('waypoint as text', {'glider': {'waypoints': [[0, 0], ['north', 5]]}}, [], None,
     'glider.waypoints: [1] must be [north_m, east_m]'),
    ('negative duration option', {}, ['--duration', '-5'], None, 'duration_s: must be > 0'),
    ('negative rtf', {}, ['--rtf', '-1'], None, '--rtf must be >= 0'),
    ('domain id out of range', {}, ['--domain-id', '300'], None, '--domain-id 300: must be in 0..232'),
    ('record into an existing directory', {}, ['--record', '{tmp}'], None, 'exists already'),
    ('params file missing', {}, ['--ros-args', '--params-file', '{tmp}/nope.yaml'], None,
     'nope.yaml: file does not exist'),
    ('params file yaml syntax', {}, [], 'autopilot:\n  ros__parameters: [1, 2\n', 'not valid YAML (line 3'),
    ('params file unknown node', {}, [], {'autopilt': {'ros__parameters': {'rate_hz': 2.0}}},
     "no node of this run is called 'autopilt'"),
    ('params file without ros__parameters', {}, [], {'autopilot': {'rate_hz': 2.0}},
     'autopilot: must hold a ros__parameters mapping'),
    ('params file unknown parameter', {}, [], {'autopilot': {'ros__parameters': {'pitch.kpp': 1.0}}},
     "autopilot: unknown parameters ['pitch.kpp']"),
    ('params file wrong type', {}, [], {'glider_plant': {'ros__parameters': {'substeps': 'two'}}},
     "glider_plant: parameter 'substeps' must be an integer"),
    ('params file bad fault window', {}, [],
     {'imu_sensor': {'ros__parameters': {'faults.gaps_s': [50.0, 10.0]}}}, "imu_sensor: parameter 'faults.gaps_s'"),
    ('params file bad method', {}, [], {'dead_reckoning': {'ros__parameters': {'method': 'gps'}}},
     "parameter method: 'gps' is not one of"),
    ('own node for an unknown node', {}, ['--node', 'gudance=glider_gnc.guidance_node:GuidanceNode'], None,
     "'gudance' is not a node of this mission"),
    ('own node class not there', {}, ['--node', 'guidance=glider_gnc.guidance_node:NoSuchNode'], None,
     'cannot import glider_gnc.guidance_node:NoSuchNode'),
    ('own node without a class', {}, ['--node', 'guidance'], None, 'expected NAME=module:Class'),
]


def base_mission() -> dict:
    raw = yaml.safe_load((REPO / 'config' / 'default_mission.yaml').read_text())
    return merge(raw, SLOCUM)


def schema_cases() -> list[tuple]:
    """The schema table as cases of the same shape as MORE."""
    return [(f'schema {expected}', patch, [], None, expected) for patch, expected in BAD]


@contextlib.contextmanager
def trapped_start():
    """Replace the supervisor's ``run_node_set``; yields a list that records any start."""
    from glider_msgs_py import supervisor

    started: list = []
    original = supervisor.run_node_set

    def trap(*args, **kwargs):
        started.append(args)
        raise RuntimeError('the node set was started')

    supervisor.run_node_set = trap
    try:
        yield started
    finally:
        supervisor.run_node_set = original


def check(case: tuple, tmp: Path, domain_id: int) -> dict:
    """Run one case through run_mission.main: exit code, stderr, bag written, start trapped."""
    import run_mission

    name, mission, extra, params, expected = case
    tmp = tmp.resolve()   # the mission file names files by absolute path
    tmp.mkdir(parents=True, exist_ok=True)
    (tmp / 'garbage.npz').write_text('not a model')
    cfg = tmp / 'mission.yaml'
    if isinstance(mission, str):
        cfg.write_text(mission)
    else:
        cfg.write_text(yaml.safe_dump(merge(base_mission(), mission or {})).replace('{tmp}', str(tmp)))
    bag = tmp / 'bag'
    extra = [a.replace('{tmp}', str(tmp)) for a in extra]
    ros: list[str] = []
    if '--ros-args' in extra:
        i = extra.index('--ros-args')
        extra, ros = extra[:i], extra[i:]
    if params is not None:
        pf = tmp / 'params.yaml'
        pf.write_text(params if isinstance(params, str) else yaml.safe_dump(params))
        ros = ['--ros-args', '--params-file', str(pf)]
    argv = [] if '--config' in extra else ['--config', str(cfg)]
    argv += [] if '--domain-id' in extra else ['--domain-id', str(domain_id)]
    argv += [] if '--record' in extra else ['--record', str(bag)]
    err = io.StringIO()
    with trapped_start() as started, contextlib.redirect_stderr(err):
        try:
            code = run_mission.main(argv + extra + ros)
        except Exception as exc:   # a traceback is a finding, not a crash of the matrix
            code = f'{type(exc).__name__}: {exc}'
    text = err.getvalue()
    lines = [line for line in text.splitlines() if line.strip()]
    return {'exit_code': code, 'stderr': text, 'message_lines': len(lines),
            'names_it': expected in text, 'bag_written': bag.exists(), 'started': bool(started)}


def passed(result: dict) -> bool:
    return (result['exit_code'] == 2 and result['names_it'] and not result['bag_written']
            and not result['started'] and result['message_lines'] <= 3)


def run(out: Path, domain_id: int, quick: bool = False) -> list[Row]:
    """Every case (quick and full are the same)."""
    rows = []
    for k, case in enumerate(schema_cases() + MORE):
        res = check(case, out / 'bad_config' / f'case{k:02d}', domain_id)
        first = next((line.strip() for line in res['stderr'].splitlines()
                      if line.strip() and not line.startswith(('configuration error', 'error: Traceback'))), '')
        observed = (f'exit {res["exit_code"]}: {first[:160]}' + ('' if not res['bag_written'] else '; BAG WRITTEN')
                    + ('; NODES STARTED' if res['started'] else ''))
        rows.append(Row(GROUP, case[0], f'exit 2, message names "{case[4]}", nothing started or written',
                        observed, '-', passed(res), {k2: v for k2, v in res.items() if k2 != 'stderr'}))
    return rows
