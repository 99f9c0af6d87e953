"""Node parameters of the glider_sim nodes: typed declaration, dataclass fields, currents.

Imports rclpy types only (used by the node modules). Every error names the node and the
parameter.
"""
from __future__ import annotations

import dataclasses
from typing import Any

from glider_msgs_py.param_values import DYNAMIC, declare_value

from .currents import COMMON_KEYS, TYPE_KEYS, RNG_STREAM, current_from_config

CURRENT_PREFIX = 'current_'
CURRENT_NOT_MODEL = ('current_rate_hz',)   # the output rate, not a key of the current model


def declare(node, name: str, default: Any) -> Any:
    """Declare ``name`` and return its value as the type of ``default`` (int accepted as float)."""
    return declare_value(node, name, default)


def declare_fields(node, instance, prefix: str):
    """A copy of the frozen dataclass ``instance`` with each number field from the parameter
    ``prefix + field`` (declared with the instance's value as default)."""
    values = {}
    for f in dataclasses.fields(instance):
        current = getattr(instance, f.name)
        if isinstance(current, (bool, int, float)):
            values[f.name] = declare(node, prefix + f.name, current)
    try:
        return dataclasses.replace(instance, **values)
    except (TypeError, ValueError) as exc:
        raise ValueError(f'{node.get_name()}: parameters {prefix}*: {exc}') from None


def overrides(node) -> dict[str, Any]:
    """The node's parameter overrides (launch arguments / params file), name -> value."""
    return {name: p.value for name, p in (getattr(node, '_parameter_overrides', {}) or {}).items()}


def check_unknown(node, prefixes: tuple[str, ...]) -> None:
    """Refuse overrides under ``prefixes`` that the node did not declare (typos)."""
    unknown = sorted(n for n in overrides(node) if n.startswith(prefixes) and not node.has_parameter(n))
    if unknown:
        raise ValueError(f'{node.get_name()}: unknown parameter(s) {unknown}')


def current_from_parameters(node, seed: int):
    """The current model of the ``current_*`` parameters (the mission's ``current:`` keys).

    ``current_type``, ``current_speed_mps``, ``current_direction_deg`` are always declared;
    the type's extra keys (``currents.TYPE_KEYS``) are taken when given.
    """
    from glider_msgs_py.seeding import node_rng

    cfg: dict[str, Any] = {'type': declare(node, 'current_type', 'none'),
                           'speed_mps': declare(node, 'current_speed_mps', 0.0),
                           'direction_deg': declare(node, 'current_direction_deg', 0.0)}
    known = {CURRENT_PREFIX + k for keys in TYPE_KEYS.values() for k in keys}
    known |= {CURRENT_PREFIX + k for k in COMMON_KEYS}
    for name, value in overrides(node).items():
        if not name.startswith(CURRENT_PREFIX) or name in CURRENT_NOT_MODEL:
            continue
        if name not in known:
            raise ValueError(f'{node.get_name()}: unknown current parameter {name!r}; known: '
                             f'{sorted(known)}')
        if not node.has_parameter(name):
            value = node.declare_parameter(name, value, DYNAMIC).value
            is_list = hasattr(value, '__len__') and not isinstance(value, str)
            cfg[name[len(CURRENT_PREFIX):]] = [float(v) for v in value] if is_list else value
    kind = str(cfg['type']).strip().lower()
    allowed = set(COMMON_KEYS) | set(TYPE_KEYS.get(kind, ()))
    extra = sorted(CURRENT_PREFIX + k for k in cfg if k not in allowed)
    if kind in TYPE_KEYS and extra:
        raise ValueError(f'{node.get_name()}: parameter(s) {extra} do not apply to current_type '
                         f'{kind!r} (it takes {sorted(CURRENT_PREFIX + k for k in allowed)})')
    try:
        return current_from_config(cfg, rng=node_rng(seed, RNG_STREAM))
    except ValueError as exc:
        raise ValueError(f'{node.get_name()}: current parameters: {exc}') from None
