"""Mission configuration: schema, validation and the node parameters it turns into.

A mission is a YAML mapping (example with every key: ``config/default_mission.yaml``). It is
validated completely before anything starts; every problem is reported with its key path
(``glider.guidance.lookahead_m: must be > 0, got -3``). ``node_parameters`` maps a valid
mission to the ``ros__parameters`` of each node; ``node_names`` gives the node set.
"""
from __future__ import annotations

import copy
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import yaml

from . import topics as t
from .geodesy import Datum

MAX_DEPTH_M = 200.0  # rated depth of a shallow glider like the Seawing; deeper bands are refused


class ConfigError(ValueError):
    """A mission configuration problem; ``problems`` lists every one found."""

    def __init__(self, problems: list[str]) -> None:
        super().__init__('\n'.join(problems))
        self.problems = problems


# --- schema ----------------------------------------------------------------------------------
# A leaf is (kind, default, check); kind: 'float' | 'int' | 'bool' | 'str' | 'list' | 'any'.
# check(value) returns an error text or None. A nested dict is a section.
def _positive(v):
    return None if v > 0 else f'must be > 0, got {v}'


def _non_negative(v):
    return None if v >= 0 else f'must be >= 0, got {v}'


def _range(lo, hi):
    def check(v):
        return None if lo <= v <= hi else f'must be in [{lo}, {hi}], got {v}'
    return check


def _choice(*options):
    def check(v):
        return None if v in options else f'must be one of {", ".join(options)}, got {v!r}'
    return check


def _depth_band(v):
    if len(v) != 2 or not all(_is_number(x) for x in v):
        return f'must be [min_m, max_m], got {v!r}'
    lo, hi = float(v[0]), float(v[1])
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return f'must be finite, got {v!r}'
    if not 0.0 <= lo < hi <= MAX_DEPTH_M:
        return f'must satisfy 0 <= min < max <= {MAX_DEPTH_M:g} m (the vehicle limit), got {v!r}'
    return None


def _waypoints(v):
    if len(v) == 0:
        return 'must hold at least one [north_m, east_m] waypoint'
    prev = None
    for i, wp in enumerate(v):
        if not isinstance(wp, (list, tuple)) or len(wp) != 2 or not all(_is_number(x) for x in wp):
            return f'[{i}] must be [north_m, east_m], got {wp!r}'
        if not all(math.isfinite(float(x)) for x in wp):
            return f'[{i}] must be finite, got {wp!r}'
        if prev is not None and math.dist(prev, wp) < 1.0:
            return f'[{i}] duplicates the waypoint before it ({wp!r})'
        if abs(wp[0]) > 1e6 or abs(wp[1]) > 1e6:
            return f'[{i}] is more than 1000 km from the datum ({wp!r})'
        prev = [float(x) for x in wp]
    return None


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


SCHEMA: dict[str, Any] = {
    'seed': ('int', 1, _non_negative),
    'duration_s': ('float', 9600.0, _positive),
    'step_s': ('float', 0.1, _range(0.01, 1.0)),
    'datum': {
        'lat': ('float', 59.9, _range(-90.0, 90.0)),
        'lon': ('float', 10.7, _range(-180.0, 180.0)),
    },
    'current': {
        'type': ('str', 'constant', _choice('constant', 'profile', 'tidal', 'random', 'none')),
        'speed_mps': ('float', 0.2, _range(0.0, 3.0)),
        'direction_deg': ('float', 90.0, _range(-360.0, 360.0)),
        '*': ('any', None, None),   # model-specific keys, checked by glider_sim.currents
    },
    'glider': {
        'start': {
            'north_m': ('float', 0.0, _range(-1e6, 1e6)),
            'east_m': ('float', 0.0, _range(-1e6, 1e6)),
            'depth_m': ('float', 0.0, _range(0.0, MAX_DEPTH_M)),
            'heading_deg': ('float', 0.0, _range(-360.0, 360.0)),
        },
        'waypoints': ('list', [[0.0, 0.0], [1500.0, 0.0], [1500.0, 1500.0]], _waypoints),
        'guidance': {
            'law': ('str', 'ilos', _choice('ilos', 'los')),
            'lookahead_m': ('float', 15.0, _positive),
            'ki': ('float', 0.05, _non_negative),
            'acceptance_radius_m': ('float', 50.0, _positive),
            'pitch_deg': ('float', 25.0, _range(5.0, 45.0)),
            'first_dive_max_s': ('float', 300.0, _non_negative),
            'max_submerged_s': ('float', 1200.0, _non_negative),
            'dive_growth': ('float', 1.0, _range(1.0, 10.0)),
        },
        'navigation': {
            'method': ('str', 'rnn', _choice('rnn', 'slocum', 'truth', 'oracle')),
            'model': ('str', '', None),
            'current_model': ('str', 'auto', _choice('constant', 'trend', 'auto')),
        },
        'depth_band_m': ('list', [5.0, 60.0], _depth_band),
        'dvl': ('bool', False, None),
    },
    'usv': {
        'enabled': ('bool', True, None),
        'start': {
            'north_m': ('float', -50.0, _range(-1e6, 1e6)),
            'east_m': ('float', 50.0, _range(-1e6, 1e6)),
            'heading_deg': ('float', 0.0, _range(-360.0, 360.0)),
        },
        'mode': ('str', 'intercept', _choice('intercept', 'standoff')),
        'standoff_radius_m': ('float', 150.0, _range(10.0, 300.0)),
    },
}


def _defaults(schema: Mapping[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, spec in schema.items():
        if key == '*':
            continue
        out[key] = _defaults(spec) if isinstance(spec, dict) else copy.deepcopy(spec[1])
    return out


def _coerce(kind: str, value: Any) -> tuple[Any, str | None]:
    if kind == 'any':
        return value, None
    if kind == 'float':
        if not _is_number(value):
            return value, f'must be a number, got {value!r}'
        if not math.isfinite(float(value)):
            return value, f'must be finite, got {value!r}'
        return float(value), None
    if kind == 'int':
        if isinstance(value, bool) or not isinstance(value, int):
            return value, f'must be an integer, got {value!r}'
        return value, None
    if kind == 'bool':
        return (value, None) if isinstance(value, bool) else (value, f'must be true or false, got {value!r}')
    if kind == 'str':
        return (value, None) if isinstance(value, str) else (value, f'must be a string, got {value!r}')
    if kind == 'list':
        return (list(value), None) if isinstance(value, (list, tuple)) else (value, f'must be a list, got {value!r}')
    raise AssertionError(kind)


def _validate(schema: Mapping[str, Any], given: Any, path: str, problems: list[str]) -> dict[str, Any]:
    out = _defaults(schema)
    if given is None:
        return out
    if not isinstance(given, Mapping):
        problems.append(f'{path or "mission"}: must be a mapping, got {given!r}')
        return out
    for key, value in given.items():
        where = f'{path}.{key}' if path else str(key)
        spec = schema.get(key)
        if spec is None:
            if '*' in schema:
                out[key] = value
                continue
            known = ', '.join(k for k in schema if k != '*')
            problems.append(f'{where}: unknown key (known here: {known})')
            continue
        if isinstance(spec, dict):
            out[key] = _validate(spec, value, where, problems)
            continue
        kind, _, check = spec
        value, err = _coerce(kind, value)
        if err is None and check is not None:
            err = check(value)
        if err:
            problems.append(f'{where}: {err}')
        else:
            out[key] = value
    return out


def validate(raw: Any, *, base_dir: Path | None = None,
             extra_checks: list[Callable[[dict[str, Any]], list[str]]] | None = None) -> dict[str, Any]:
    """A complete mission (defaults filled in) from a parsed YAML document, or ConfigError."""
    problems: list[str] = []
    cfg = _validate(SCHEMA, raw if raw is not None else {}, '', problems)
    if not problems:
        try:
            Datum(cfg['datum']['lat'], cfg['datum']['lon'])
        except ValueError as exc:
            problems.append(f'datum: {exc}')
        model = cfg['glider']['navigation']['model']
        if model:
            p = Path(model)
            if not p.is_absolute() and base_dir is not None:
                p = base_dir / p
            if not p.is_file():
                problems.append(f'glider.navigation.model: file {p} does not exist')
            else:
                cfg['glider']['navigation']['model'] = str(p.resolve())
        for check in extra_checks or []:
            problems += check(cfg)
    if problems:
        raise ConfigError(problems)
    return cfg


def load(path: str | Path, overrides: Mapping[str, Any] | None = None, **kwargs: Any) -> dict[str, Any]:
    """Read and validate a mission file (top-level ``overrides`` applied first).

    ConfigError names the file for unreadable YAML.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError([f'{path}: cannot read the mission file ({exc.strerror or exc})']) from None
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f' (line {mark.line + 1}, column {mark.column + 1})' if mark else ''
        raise ConfigError([f'{path}: not valid YAML{where}: {getattr(exc, "problem", exc)}']) from None
    if overrides:
        if not isinstance(raw, Mapping):
            raw = {} if raw is None else raw
        if isinstance(raw, Mapping):
            raw = {**raw, **overrides}
    return validate(raw, base_dir=path.parent, **kwargs)


# --- node set and parameters -------------------------------------------------------------------
def node_names(cfg: Mapping[str, Any], *, record: bool = True) -> list[str]:
    """Lockstep nodes of the mission (the clock owner is not among them)."""
    names = [t.GLIDER_PLANT, t.IMU, t.PRESSURE, t.GPS, t.DEAD_RECKONING, t.GUIDANCE, t.AUTOPILOT]
    if cfg['glider']['dvl']:
        names.append(t.DVL)
    if cfg['usv']['enabled']:
        names += [t.USV_PLANT, t.USV_NAV, t.ACOUSTIC, t.TARGET_ESTIMATOR, t.CB_TRACKER, t.USV_AUTOPILOT]
    if record:
        names.append(t.RECORDER)
    return names


def _current_params(cfg: Mapping[str, Any]) -> dict[str, Any]:
    return {f'current_{k}': _param_value(v) for k, v in cfg['current'].items()}


def _param_value(v: Any) -> Any:
    """YAML value -> a ROS parameter value (lists of numbers become float arrays)."""
    if isinstance(v, (list, tuple)):
        if all(_is_number(x) for x in v):
            return [float(x) for x in v]
        return [str(x) for x in v]
    return v


def node_parameters(cfg: Mapping[str, Any], *, bag_path: str = '', rtf: float = 0.0,
                    stall_timeout_s: float = 20.0, record: bool = True) -> dict[str, dict[str, Any]]:
    """``{node_name: {param: value}}`` for every node of the mission, plus the clock owner."""
    g, u = cfg['glider'], cfg['usv']
    datum = {'datum_lat_deg': cfg['datum']['lat'], 'datum_lon_deg': cfg['datum']['lon']}
    start = g['start']
    names = node_names(cfg, record=record)
    common = {'use_sim_time': True, 'seed': cfg['seed'], 'lockstep_tick_s': cfg['step_s']}
    params: dict[str, dict[str, Any]] = {n: dict(common) for n in names}
    params[t.GLIDER_PLANT].update({
        'initial_north_m': start['north_m'], 'initial_east_m': start['east_m'],
        'initial_depth_m': start['depth_m'], 'initial_heading_deg': start['heading_deg'],
        **_current_params(cfg)})
    params[t.GPS].update(datum)
    params[t.DEAD_RECKONING].update({
        'method': g['navigation']['method'], 'model_path': g['navigation']['model'],
        'current_model': g['navigation']['current_model'],
        'initial_north_m': start['north_m'], 'initial_east_m': start['east_m'], **datum})
    wps = g['waypoints']
    params[t.GUIDANCE].update({
        'law': g['guidance']['law'], 'lookahead_m': g['guidance']['lookahead_m'],
        'ki': g['guidance']['ki'], 'acceptance_radius_m': g['guidance']['acceptance_radius_m'],
        'pitch_abs_deg': g['guidance']['pitch_deg'],
        'first_dive_max_s': g['guidance']['first_dive_max_s'],
        'max_submerged_s': g['guidance']['max_submerged_s'],
        'dive_growth': g['guidance']['dive_growth'],
        'waypoints_north_m': [float(w[0]) for w in wps], 'waypoints_east_m': [float(w[1]) for w in wps],
        'depth_min_m': float(g['depth_band_m'][0]), 'depth_max_m': float(g['depth_band_m'][1])})
    if u['enabled']:
        params[t.USV_PLANT].update({
            'initial_north_m': u['start']['north_m'], 'initial_east_m': u['start']['east_m'],
            'initial_heading_deg': u['start']['heading_deg'], **_current_params(cfg)})
        params[t.USV_NAV].update(datum)
        params[t.CB_TRACKER].update({'mode': u['mode'], 'standoff_radius_m': u['standoff_radius_m']})
    if record:
        params[t.RECORDER]['bag_path'] = bag_path
    params[t.CLOCK] = {'step_s': cfg['step_s'], 'duration_s': cfg['duration_s'], 'rtf': float(rtf),
                       'expected_nodes': names, 'stall_timeout_s': float(stall_timeout_s)}
    return params


def params_file_text(params: Mapping[str, Mapping[str, Any]]) -> str:
    """The node parameters as a ROS 2 parameters YAML (``--ros-args --params-file``)."""
    doc = {node: {'ros__parameters': dict(values)} for node, values in params.items()}
    return yaml.safe_dump(doc, sort_keys=False, default_flow_style=None)
