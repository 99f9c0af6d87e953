"""The benchmark table: rows, medians and the printed table shared by the benchmark scripts."""
from __future__ import annotations

import statistics

import machine


def row(what: str, value: float | None, unit: str, target: str = '', met: bool | None = None,
        note: str = '', fmt: str = '.1f') -> dict:
    """One line of the table (met None: no target)."""
    return {'what': what, 'value': value, 'unit': unit, 'target': target, 'met': met,
            'note': note, 'fmt': fmt}


def median(values: list[float]) -> float:
    return statistics.median(values)


def sim_text(duration_s: float) -> str:
    """'600 s' or '2 h' of sim time."""
    return f'{duration_s / 3600:g} h' if duration_s >= 3600 else f'{duration_s:g} s'


def format_table(rows: list[dict], info: dict, quick: bool) -> str:
    lines = [f'machine: {machine.summary_line(info)}',
             f'mode: {"quick" if quick else "full"}; each figure the median of several runs', '']
    head = ('benchmark', 'value', 'unit', 'target', 'status')
    width = max(len(r['what']) for r in rows) if rows else 20
    lines.append(f'{head[0]:<{width}}  {head[1]:>10}  {head[2]:<15} {head[3]:<28} {head[4]}')
    for r in rows:
        value = '-' if r['value'] is None else format(r['value'], r['fmt'])
        status = '' if r['met'] is None else ('met' if r['met'] else 'MISSED')
        lines.append(f'{r["what"]:<{width}}  {value:>10}  {r["unit"]:<15} {r["target"]:<28} {status}'
                     + (f'   {r["note"]}' if r['note'] else ''))
    return '\n'.join(lines)
