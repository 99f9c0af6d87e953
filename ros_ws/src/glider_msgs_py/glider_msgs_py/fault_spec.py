"""Fault specifications of the fault injector: which topic, when, and which fields get what.

A spec is one string ``"TOPIC_KEY START_S END_S FIELD=VALUE [FIELD=VALUE ...]"``:

    glider_imu 100 101 angular_velocity.x=nan
    glider_actuator_command 40 42 position[2]=inf
    glider_gps 0 300 status.status=-1 latitude=nan longitude=nan altitude=nan
    usv_acoustic_fix 200 380 pose.covariance[0]=-1

Every message of the topic due in [START_S, END_S) of sim time is replaced by a copy of the
latest real one with the fields set. FIELD is a dotted path with ``[i]`` indices; VALUE is a
number (``nan``, ``inf`` and ``-inf`` included; an integer stays an integer). No rclpy here.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

_PART = re.compile(r'^([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)$')


class FaultSpecError(ValueError):
    """A fault specification that cannot be parsed (the message quotes it)."""


@dataclass(frozen=True)
class FieldSet:
    """One assignment: ``path`` as ((attribute, (index, ...)), ...) and the value."""

    text: str
    path: tuple[tuple[str, tuple[int, ...]], ...]
    value: float | int

    def apply(self, msg: Any) -> None:
        """Set the field on ``msg`` (a rosidl or light message object)."""
        obj = msg
        for k, (name, indices) in enumerate(self.path):
            last = k == len(self.path) - 1
            if not hasattr(obj, name):
                raise FaultSpecError(f'{self.text}: {type(obj).__name__} has no field {name!r}')
            if last and not indices:
                current = getattr(obj, name)
                setattr(obj, name, _typed(self.value, current, self.text))
                return
            obj_next = getattr(obj, name)
            for j, i in enumerate(indices):
                if last and j == len(indices) - 1:
                    try:
                        obj_next[i] = _typed(self.value, obj_next[i], self.text)
                    except IndexError:
                        raise FaultSpecError(f'{self.text}: index {i} is beyond the {len(obj_next)} '
                                             f'entries of {name}') from None
                    return
                obj_next = obj_next[i]
            obj = obj_next


def _typed(value: float | int, current: Any, text: str) -> Any:
    if isinstance(current, bool):
        raise FaultSpecError(f'{text}: boolean fields are not injected')
    if isinstance(current, int) and not isinstance(current, float):
        if isinstance(value, float):
            raise FaultSpecError(f'{text}: the field is an integer, got {value}')
        return int(value)
    return float(value)


def _value(text: str, spec: str) -> float | int:
    if re.fullmatch(r'[-+]?\d+', text):
        return int(text)
    try:
        return float(text)   # accepts nan, inf, -inf, 1e9
    except ValueError:
        raise FaultSpecError(f'fault {spec!r}: value {text!r} is not a number') from None


def _path(text: str, spec: str) -> tuple[tuple[str, tuple[int, ...]], ...]:
    out = []
    for part in text.split('.'):
        m = _PART.match(part)
        if not m:
            raise FaultSpecError(f'fault {spec!r}: field path {text!r} is not NAME[.NAME][i]...')
        out.append((m.group(1), tuple(int(i) for i in re.findall(r'\[(\d+)\]', m.group(2)))))
    return tuple(out)


@dataclass(frozen=True)
class FaultSpec:
    """A parsed spec: topic key, sim-time window [start_s, end_s), assignments."""

    text: str
    key: str
    start_s: float
    end_s: float
    sets: tuple[FieldSet, ...]

    def active(self, t_s: float) -> bool:
        return self.start_s <= t_s < self.end_s

    def apply(self, msg: Any) -> None:
        for s in self.sets:
            s.apply(msg)


def parse(spec: str, known_keys: set[str] | None = None) -> FaultSpec:
    """Parse one spec string (FaultSpecError names what is wrong)."""
    words = spec.split()
    if len(words) < 4:
        raise FaultSpecError(f'fault {spec!r}: expected "TOPIC_KEY START_S END_S FIELD=VALUE ..."')
    key, start, end, *sets = words
    if known_keys is not None and key not in known_keys:
        raise FaultSpecError(f'fault {spec!r}: {key!r} is not a lockstep topic key; known: '
                             f'{sorted(known_keys)}')
    try:
        t0, t1 = float(start), float(end)
    except ValueError:
        raise FaultSpecError(f'fault {spec!r}: START_S and END_S must be numbers') from None
    if not (math.isfinite(t0) and math.isfinite(t1) and 0.0 < t0 < t1):
        raise FaultSpecError(f'fault {spec!r}: need 0 < START_S < END_S (finite seconds; stamp 0 '
                             'cannot be injected, nothing runs before it)')
    assignments = []
    for s in sets:
        field, eq, value = s.partition('=')
        if not eq or not field:
            raise FaultSpecError(f'fault {spec!r}: {s!r} is not FIELD=VALUE')
        assignments.append(FieldSet(s, _path(field, spec), _value(value, spec)))
    return FaultSpec(spec, key, t0, t1, tuple(assignments))
