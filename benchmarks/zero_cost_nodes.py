"""The mission's nodes with their work taken out: the runtime's floor (issue 9).

``Zero_<node>`` (e.g. ``Zero_glider_plant``) is the real node class of that node with every
lockstep step replaced by a replay: until each of the step's outputs has been produced once,
the real step runs; after that the step returns the last message of every due output again,
restamped, without reading its inputs. Topics, rates, message types and sizes, subscriptions,
lockstep bookkeeping, delivery and recording stay those of the real graph; only the nodes'
own computation is gone. Use it through the run script::

    PYTHONPATH=benchmarks scripts/run_mission.py --node glider_plant=zero_cost_nodes:Zero_glider_plant ...

``benchmarks/graph_floor.py`` runs the whole set this way.
"""
from __future__ import annotations

import struct
from typing import Any

from glider_msgs_py.node_set import NODE_CLASSES, node_class
from glider_msgs_py.stamps import NS_PER_S

_STAMP = struct.Struct('<iI')
PREFIX = 'Zero_'


def restamp(msg: Any, t_ns: int) -> Any:
    """Raw CDR bytes with the header stamp set to t_ns (message objects are stamped by the
    lockstep base when published)."""
    if isinstance(msg, (bytes, bytearray, memoryview)):
        data = bytearray(msg)
        _STAMP.pack_into(data, 4, *divmod(t_ns, NS_PER_S))
        return bytes(data)
    return msg


def replay_step(node: Any, step: Any) -> Any:
    """A step callback that runs ``step``'s own until every output was seen, then replays."""
    real = step.callback
    last: dict[str, Any] = {}

    def callback(t_ns: int, inputs: dict[str, Any]) -> dict[str, Any]:
        due = [k for k in step.outputs if node.due(k, t_ns)]
        if all(k in last for k in due):
            return {k: restamp(last[k], t_ns) for k in due}
        produced = real(t_ns, inputs) or {}
        last.update(produced)
        return produced

    return callback


def zero_cost(real: type) -> type:
    """Subclass of the lockstep node class ``real`` whose steps replay (see the module doc)."""

    class ZeroCost(real):  # type: ignore[misc, valid-type]
        def __init__(self, **kwargs: Any) -> None:
            super().__init__(**kwargs)
            for step in self._steps:
                step.callback = replay_step(self, step)

    ZeroCost.__name__ = ZeroCost.__qualname__ = f'ZeroCost{real.__name__}'
    return ZeroCost


def __getattr__(name: str) -> type:
    if name.startswith(PREFIX) and name[len(PREFIX):] in NODE_CLASSES:
        cls = zero_cost(node_class(name[len(PREFIX):]))
        globals()[name] = cls
        return cls
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
