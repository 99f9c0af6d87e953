"""Typed ROS parameter values: one rule for every node of the project.

A parameter declared with dynamic typing (so a params file may write ``1`` for a float) comes
back as the type of its default: int accepted for float, bool never taken for a number,
non-finite numbers refused. Errors name the node and the parameter.
"""
from __future__ import annotations

import math
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor

DYNAMIC = ParameterDescriptor(dynamic_typing=True)


def coerce(node_name: str, name: str, value: Any, default: Any) -> Any:
    """``value`` as the type of ``default``, or ValueError naming the node and parameter."""
    where = f'{node_name}: parameter {name!r}'
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f'{where} must be true or false, got {value!r}')
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f'{where} must be an integer, got {value!r}')
        return value
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f'{where} must be a number, got {value!r}')
        if not math.isfinite(float(value)):
            raise ValueError(f'{where} must be finite, got {value!r}')
        return float(value)
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ValueError(f'{where} must be a string, got {value!r}')
        return value
    return value


def declare_value(node, name: str, default: Any) -> Any:
    """Declare ``name`` (any type accepted) and return its value coerced to ``default``'s type."""
    return coerce(node.get_name(), name, node.declare_parameter(name, default, DYNAMIC).value,
                  default)
