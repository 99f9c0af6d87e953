"""Mission configuration: defaults, parameters, and bad input rejected with its key path."""
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from glider_msgs_py import mission_config as mc

REPO = Path(__file__).resolve().parents[1]

BAD = [  # (config patch, text the error must contain)
    ({'sedd': 3}, 'sedd: unknown key'),
    ({'seed': 'one'}, 'seed: must be an integer'),
    ({'seed': -1}, 'seed: must be >= 0'),
    ({'duration_s': 0}, 'duration_s: must be > 0'),
    ({'duration_s': '2h'}, 'duration_s: must be a number'),
    ({'step_s': 5.0}, 'step_s: must be in'),
    ({'datum': {'lat': 95.0}}, 'datum.lat: must be in [-90.0, 90.0]'),
    ({'datum': {'lon': -200.0}}, 'datum.lon: must be in [-180.0, 180.0]'),
    ({'datum': {'lat': float('nan')}}, 'datum.lat: must be finite'),
    ({'datum': 'oslo'}, 'datum: must be a mapping'),
    ({'current': {'type': 'whirlpool'}}, 'current.type: must be one of'),
    ({'current': {'speed_mps': -0.1}}, 'current.speed_mps: must be in'),
    ({'glider': {'waypoints': []}}, 'glider.waypoints: must hold at least one'),
    ({'glider': {'waypoints': [[0, 0], [0, 0]]}}, 'glider.waypoints: [1] duplicates'),
    ({'glider': {'waypoints': [[0, 0], [float('nan'), 5]]}}, 'glider.waypoints: [1] must be finite'),
    ({'glider': {'waypoints': [[0, 0, 0]]}}, 'glider.waypoints: [0] must be [north_m, east_m]'),
    ({'glider': {'waypoints': 'north'}}, 'glider.waypoints: must be a list'),
    ({'glider': {'guidance': {'lookahead_m': -3}}}, 'glider.guidance.lookahead_m: must be > 0'),
    ({'glider': {'guidance': {'law': 'pure_pursuit'}}}, 'glider.guidance.law: must be one of'),
    ({'glider': {'guidance': {'ki': -0.1}}}, 'glider.guidance.ki: must be >= 0'),
    ({'glider': {'guidance': {'acceptance_radius_m': 0}}}, 'glider.guidance.acceptance_radius_m: must be > 0'),
    ({'glider': {'guidance': {'lookahed_m': 3}}}, 'glider.guidance.lookahed_m: unknown key'),
    ({'glider': {'depth_band_m': [60, 5]}}, 'glider.depth_band_m: must satisfy 0 <= min < max'),
    ({'glider': {'depth_band_m': [5, 900]}}, 'glider.depth_band_m: must satisfy 0 <= min < max <= 200'),
    ({'glider': {'depth_band_m': [5]}}, 'glider.depth_band_m: must be [min_m, max_m]'),
    ({'glider': {'start': {'depth_m': -4}}}, 'glider.start.depth_m: must be in'),
    ({'glider': {'navigation': {'method': 'gps'}}}, 'glider.navigation.method: must be one of'),
    ({'glider': {'navigation': {'model': 'no_such_model.npz'}}}, 'glider.navigation.model: file'),
    ({'glider': {'navigation': {'current_model': 'harmonic'}}},
     'glider.navigation.current_model: must be one of'),
    ({'glider': {'dvl': 'yes'}}, 'glider.dvl: must be true or false'),
    ({'usv': {'mode': 'chase'}}, 'usv.mode: must be one of'),
    ({'usv': {'enabled': 1}}, 'usv.enabled: must be true or false'),
    ({'usv': {'standoff_radius_m': 1000}}, 'usv.standoff_radius_m: must be in'),
]


def _merge(base: dict, patch: dict) -> dict:
    out = dict(base)
    for k, v in patch.items():
        out[k] = _merge(base[k], v) if isinstance(v, dict) and isinstance(base.get(k), dict) else v
    return out


@pytest.fixture(scope='module')
def default_raw() -> dict:
    return yaml.safe_load((REPO / 'config' / 'default_mission.yaml').read_text())


def test_default_mission_is_valid_and_complete(default_raw):
    cfg = mc.validate(default_raw)
    assert cfg == mc.validate({})   # the file documents exactly the built-in defaults
    assert cfg['current']['speed_mps'] == 0.2 and cfg['glider']['guidance']['law'] == 'ilos'


@pytest.mark.parametrize('patch,expected', BAD, ids=[e for _, e in BAD])
def test_bad_config_names_the_key(default_raw, patch, expected, tmp_path):
    with pytest.raises(mc.ConfigError) as err:
        mc.validate(_merge(default_raw, patch), base_dir=tmp_path)
    assert expected in str(err.value)


def test_all_problems_are_reported_at_once(default_raw):
    with pytest.raises(mc.ConfigError) as err:
        mc.validate(_merge(default_raw, {'seed': 'x', 'usv': {'mode': 'y'}, 'extra': 1}))
    assert len(err.value.problems) == 3


def test_unreadable_yaml_names_file_and_line(tmp_path):
    bad = tmp_path / 'broken.yaml'
    bad.write_text('seed: 1\nglider: [unclosed\n')
    with pytest.raises(mc.ConfigError, match=r'broken.yaml: not valid YAML \(line'):
        mc.load(bad)
    with pytest.raises(mc.ConfigError, match='cannot read'):
        mc.load(tmp_path / 'missing.yaml')


def test_node_parameters_follow_the_config(default_raw):
    cfg = mc.validate(_merge(default_raw, {'usv': {'mode': 'standoff'}, 'glider': {
        'dvl': True, 'navigation': {'method': 'rnn', 'model': '', 'current_model': 'trend'}}}))
    params = mc.node_parameters(cfg, bag_path='/tmp/x')
    assert 'dvl_sensor' in params and params['cb_tracker']['mode'] == 'standoff'
    assert params['dead_reckoning']['current_model'] == 'trend'
    assert params['guidance']['waypoints_east_m'] == [0.0, 0.0, 1500.0]
    assert params['glider_plant']['current_direction_deg'] == 90.0
    assert params['clock']['expected_nodes'] == mc.node_names(cfg)
    text = mc.params_file_text(params)
    assert yaml.safe_load(text)['gps_sensor']['ros__parameters']['datum_lat_deg'] == 59.9
    no_usv = mc.validate(_merge(default_raw, {'usv': {'enabled': False}}))
    assert 'usv_plant' not in mc.node_names(no_usv)


def test_run_script_exits_2_before_starting_anything(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text(yaml.safe_dump({'glider': {'guidance': {'lookahead_m': -1}}}))
    record = tmp_path / 'bag'
    proc = subprocess.run([sys.executable, str(REPO / 'scripts' / 'run_mission.py'), '--config', str(bad),
                           '--record', str(record)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert 'glider.guidance.lookahead_m: must be > 0' in proc.stderr
    assert not record.exists()
