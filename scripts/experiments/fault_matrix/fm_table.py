"""The fault matrix table: one row per case (case, expected, observed, data lost, pass).

Rows are kept in ``results.json`` (``{'rows': [...], 'meta': {...}}``) and rendered to
``results.md``. A run of some groups replaces every row of those groups and keeps the other
groups' rows, so the long run and the rest of the matrix can be run separately into the same
directory. ``meta['groups']`` says when and in which mode each group's rows were written (a
group kept from a file without that record: ``written`` None, ``file_written`` the time of
that file); results.md shows it under each group's heading.
"""
from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any


@dataclass
class Row:
    """One case of the matrix.

    group: the issue's behaviour (1 bad config ... 7 determinism); case: a short unique name;
    expected / observed: what the graph must do and what it did (text); data_lost: what the
    bag is missing because of the fault (text, '-' when nothing); passed: observed == expected;
    figures: the numbers behind the observation (wall seconds, counters, sizes).
    """

    group: str
    case: str
    expected: str
    observed: str
    data_lost: str
    passed: bool
    figures: dict[str, Any] = field(default_factory=dict)


def _load(out: Path) -> dict:
    path = out / 'results.json'
    return json.loads(path.read_text()) if path.is_file() else {}


def load_rows(out: Path) -> list[dict]:
    """Rows already in ``out/results.json`` ([] if none)."""
    return list(_load(out).get('rows', []))


def save(out: Path, rows: list[Row], meta: dict[str, Any]) -> tuple[Path, Path]:
    """Merge ``rows`` into ``out/results.json`` (the rows of their groups replaced), write
    results.md."""
    out.mkdir(parents=True, exist_ok=True)
    groups = {r.group for r in rows}
    old = _load(out)
    old_meta = old.get('meta', {})
    kept = [r for r in old.get('rows', []) if r['group'] not in groups]
    merged = kept + [asdict(r) for r in rows]
    merged.sort(key=lambda r: (r['group'], r['case']))
    written = time.strftime('%Y-%m-%d %H:%M:%S')
    stamps = {g: v for g, v in old_meta.get('groups', {}).items() if g not in groups}
    for r in kept:
        stamps.setdefault(r['group'], {'mode': old_meta.get('mode'), 'written': None,
                                       'file_written': old_meta.get('written')})
    stamps.update({g: {'mode': meta.get('mode'), 'written': written} for g in groups})
    meta = {**meta, 'written': written, 'groups': dict(sorted(stamps.items()))}
    doc = {'meta': meta, 'rows': merged}
    js = out / 'results.json'
    js.write_text(json.dumps(doc, indent=2, default=str) + '\n')
    md = out / 'results.md'
    md.write_text(markdown(merged, doc['meta']))
    return js, md


def _cell(text: Any) -> str:
    return str(text).replace('|', '\\|').replace('\n', ' ')


def markdown(rows: list[dict], meta: dict[str, Any]) -> str:
    """The table as Markdown (one section per behaviour group)."""
    passed = sum(1 for r in rows if r['passed'])
    lines = ['# Fault matrix', '',
             f'{passed} of {len(rows)} cases as expected. '
             f'Mode: {meta.get("mode", "?")}; written {meta.get("written", "")}.', '']
    group = None
    for r in rows:
        if r['group'] != group:
            group = r['group']
            lines += ['', f'## {group}', '']
            stamp = meta.get('groups', {}).get(group)
            if stamp and stamp.get('written'):
                lines += [f'Rows written {stamp["written"]} (mode {stamp.get("mode", "?")}).', '']
            elif stamp:
                lines += [f'Rows kept from an earlier run (in the results written '
                          f'{stamp.get("file_written") or "?"}, mode {stamp.get("mode", "?")}).', '']
            lines += ['| case | expected | observed | data lost | ok |', '|---|---|---|---|---|']
        lines.append(f'| {_cell(r["case"])} | {_cell(r["expected"])} | {_cell(r["observed"])} | '
                     f'{_cell(r["data_lost"])} | {"yes" if r["passed"] else "**NO**"} |')
    return '\n'.join(lines) + '\n'
