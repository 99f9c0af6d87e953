"""The fault matrix script itself: --quick on a group writes results.json and results.md with
one row per case, merges later groups into the same files, and exits 0 only when every case
behaved as expected. (The other groups' quick forms run in tests/test_robustness_*.py, which
call the same case functions.)"""
import json
import subprocess
import sys
from pathlib import Path

import conftest

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / 'scripts' / 'experiments' / 'fault_matrix' / 'run.py'
sys.path.insert(0, str(SCRIPT.parent))
from fm_table import Row, load_rows, markdown, save  # noqa: E402


def test_quick_bad_config_group_writes_the_table(tmp_path):
    proc = subprocess.run([sys.executable, str(SCRIPT), '--out', str(tmp_path), '--quick', '--groups',
                           'bad_config', '--domain-id', str(next(conftest._domains) % 150)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    doc = json.loads((tmp_path / 'results.json').read_text())
    rows = doc['rows']
    assert doc['meta']['mode'] == 'quick' and len(rows) >= 45
    assert all(r['passed'] and r['group'] == '1 bad input before start' for r in rows)
    assert all(r['observed'].startswith('exit 2:') for r in rows)
    md = (tmp_path / 'results.md').read_text()
    assert f'{len(rows)} of {len(rows)} cases as expected' in md and '| case | expected |' in md


def test_rows_of_a_later_run_replace_their_groups_and_keep_the_others(tmp_path):
    save(tmp_path, [Row('2 g', 'a', 'x', 'y', '-', True), Row('2 g', 'old', 'x', 'y', '-', True),
                    Row('1 g', 'b', 'x', 'y', '-', False)], {'mode': 'full'})
    save(tmp_path, [Row('2 g', 'a', 'x', 'again', '-', False), Row('3 g', 'c', 'x|y', 'y', '1 s', True)],
         {'mode': 'full'})
    rows = load_rows(tmp_path)
    assert [(r['case'], r['observed']) for r in rows] == [('b', 'y'), ('a', 'again'), ('c', 'y')]
    text = markdown(rows, {'mode': 'full'})
    assert '1 of 3 cases as expected' in text and 'x\\|y' in text and '**NO**' in text
    # each group says when its rows were written; a kept group keeps its stamp
    stamps = json.loads((tmp_path / 'results.json').read_text())['meta']['groups']
    assert set(stamps) == {'1 g', '2 g', '3 g'} and all(v['written'] for v in stamps.values())
    assert (tmp_path / 'results.md').read_text().count('Rows written ') == 3


def test_rows_kept_from_a_file_without_stamps_are_marked(tmp_path):
    (tmp_path / 'results.json').write_text(json.dumps(
        {'meta': {'mode': 'full', 'written': '2026-01-01 00:00:00'},
         'rows': [{'group': '5 g', 'case': 'long', 'expected': 'x', 'observed': 'y', 'data_lost': '-',
                   'passed': True, 'figures': {}}]}))
    save(tmp_path, [Row('3 g', 'c', 'x', 'y', '-', True)], {'mode': 'full'})
    stamps = json.loads((tmp_path / 'results.json').read_text())['meta']['groups']
    assert stamps['5 g'] == {'mode': 'full', 'written': None, 'file_written': '2026-01-01 00:00:00'}
    md = (tmp_path / 'results.md').read_text()
    assert 'Rows kept from an earlier run (in the results written 2026-01-01 00:00:00, mode full).' in md
    assert md.count('Rows written ') == 1


def test_bad_options_exit_2(tmp_path):
    for args, text in ((['--groups', 'nope'], 'unknown'), (['--domain-id', '200'], '--domain-id')):
        proc = subprocess.run([sys.executable, str(SCRIPT), '--out', str(tmp_path), *args],
                              capture_output=True, text=True, timeout=60)
        assert proc.returncode == 2 and text in proc.stderr
