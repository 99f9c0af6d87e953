"""Node parameters of the injected sensor faults (``sensors.faults``), declared under ``faults.``.

``faults.gaps_s`` (IMU) and ``faults.no_fix_s`` (GPS) are flat lists of window bounds
[start_s, end_s, ...]; ``faults.spikes_s``, ``faults.spike_probability`` and
``faults.spike_pa`` are the pressure spikes. Errors name the node and the parameter.
"""
from __future__ import annotations

from glider_msgs_py.param_values import DYNAMIC
from glider_msgs_py.seeding import node_rng

from .node_params import declare
from .sensors.faults import FaultWindows, SpikeParams

PREFIX = 'faults.'


def _numbers(node, name: str) -> list[float]:
    value = node.declare_parameter(name, [], DYNAMIC).value
    if value is None:
        return []
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [value]
    try:
        return [float(v) for v in value]
    except (TypeError, ValueError):
        raise ValueError(f'{node.get_name()}: parameter {name!r} must be a list of seconds, '
                         f'got {value!r}') from None


def declare_windows(node, name: str) -> FaultWindows:
    """Outage windows of parameter ``faults.<name>`` ([] = none)."""
    full = PREFIX + name
    try:
        return FaultWindows.from_flat(_numbers(node, full))
    except ValueError as exc:
        raise ValueError(f'{node.get_name()}: parameter {full!r}: {exc}') from None


def declare_spikes(node) -> SpikeParams:
    """Pressure spike parameters (``faults.spikes_s``, ``faults.spike_probability``,
    ``faults.spike_pa``)."""
    try:
        return SpikeParams(tuple(_numbers(node, PREFIX + 'spikes_s')),
                           declare(node, PREFIX + 'spike_probability', 0.0),
                           declare(node, PREFIX + 'spike_pa', SpikeParams().magnitude_pa))
    except ValueError as exc:
        raise ValueError(f'{node.get_name()}: parameters {PREFIX}spike*: {exc}') from None


def fault_rng(seed: int, node_name: str):
    """The faults' own random stream (the sensor's noise stream stays as without faults)."""
    return node_rng(seed, f'{node_name}/faults')
