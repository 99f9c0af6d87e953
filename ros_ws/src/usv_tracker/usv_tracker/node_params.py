"""ROS parameters <-> the frozen parameter dataclasses of the usv_tracker cores.

Every field of a parameter dataclass becomes a node parameter named
``<prefix><field>`` (nested dataclasses: ``<prefix><field>.<subfield>``) with the dataclass
default, so ``ros2 param list`` shows the whole tuning and a params file can set any of it.
Numbers are accepted as int or float; a value of the wrong kind, an unknown parameter under one
of the node's prefixes, or a value the dataclass rejects raises ValueError naming the node and
the parameter.
"""
from __future__ import annotations

import dataclasses
from typing import Any

from glider_msgs_py.param_values import coerce, declare_value  # noqa: F401 (re-exported)


def declare_dataclass(node, cls, prefix: str = '', names: dict[str, str] | None = None,
                      default: Any = None):
    """An instance of ``cls`` built from node parameters ``prefix + field`` (declared here).

    ``names`` renames parameters (full dotted name -> parameter name), for the flat keys the
    mission config uses. ``default``: the instance whose values are the parameter defaults
    (else cls()).
    """
    base = default if default is not None else cls()
    names = names or {}
    values: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        current = getattr(base, f.name)
        name = prefix + f.name
        if dataclasses.is_dataclass(current):
            values[f.name] = declare_dataclass(node, type(current), name + '.', names, default=current)
            continue
        values[f.name] = declare_value(node, names.get(name, name), current)
    try:
        return cls(**values)
    except (TypeError, ValueError) as exc:
        raise ValueError(f'{node.get_name()}: bad parameters {prefix}*: {exc}') from None


def check_unknown(node, prefixes: tuple[str, ...], known_names: set[str]) -> None:
    """Refuse parameters under the node's own prefixes that nothing declared (typos)."""
    overrides = getattr(node, '_parameter_overrides', {}) or {}
    unknown = sorted(k for k in overrides
                     if k not in known_names and not node.has_parameter(k)
                     and any(k.startswith(p) for p in prefixes))
    if unknown:
        raise ValueError(f'{node.get_name()}: unknown parameter(s) {unknown}; '
                         f'declared: {sorted(n for n in node._parameters if n.startswith(prefixes))}')
