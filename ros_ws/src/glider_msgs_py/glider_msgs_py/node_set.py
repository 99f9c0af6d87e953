"""Every node of the graph: its name and the class that implements it ('module:Class').

The run script builds a mission's node set from here; each class takes ``**kwargs`` for
``rclpy.node.Node`` (``parameter_overrides``, ``context``, ``node_name``) and each module has a
``main()`` that runs the node alone (``python -m module`` or its console script).
"""
from __future__ import annotations

import importlib

from . import topics as t

NODE_CLASSES: dict[str, str] = {
    t.RECORDER: 'glider_msgs_py.recorder_node:RecorderNode',
    t.GLIDER_PLANT: 'glider_sim.plant_node:GliderPlantNode',
    t.IMU: 'glider_sim.imu_node:ImuNode',
    t.PRESSURE: 'glider_sim.pressure_node:PressureNode',
    t.GPS: 'glider_sim.gps_node:GpsNode',
    t.DVL: 'glider_sim.dvl_node:DvlNode',
    t.DEAD_RECKONING: 'glider_gnc.dead_reckoning_node:DeadReckoningNode',
    t.GUIDANCE: 'glider_gnc.guidance_node:GuidanceNode',
    t.AUTOPILOT: 'glider_gnc.autopilot_node:AutopilotNode',
    t.USV_PLANT: 'usv_tracker.otter_node:OtterPlantNode',
    t.USV_NAV: 'usv_tracker.usv_navigation_node:UsvNavigationNode',
    t.ACOUSTIC: 'usv_tracker.acoustic_node:AcousticPositioningNode',
    t.TARGET_ESTIMATOR: 'usv_tracker.target_estimator_node:TargetEstimatorNode',
    t.CB_TRACKER: 'usv_tracker.cb_tracker_node:CbTrackerNode',
    t.USV_AUTOPILOT: 'usv_tracker.usv_autopilot_node:UsvAutopilotNode',
    t.REPLAY: 'glider_msgs_py.replay_node:ReplayNode',
    t.FOXGLOVE_BRIDGE: 'glider_msgs_py.foxglove_bridge_node:FoxgloveBridgeNode',
}

GLIDER_NODES = (t.GLIDER_PLANT, t.IMU, t.PRESSURE, t.GPS, t.DEAD_RECKONING, t.GUIDANCE, t.AUTOPILOT)
USV_NODES = (t.USV_PLANT, t.USV_NAV, t.ACOUSTIC, t.TARGET_ESTIMATOR, t.CB_TRACKER, t.USV_AUTOPILOT)


def module_of(node: str) -> str:
    """Python module implementing ``node``."""
    return NODE_CLASSES[node].split(':')[0]


def split_spec(spec: str) -> tuple[str, str]:
    """``'name'`` or ``'name=module:Class'`` -> (node name, 'module:Class')."""
    name, _, path = spec.partition('=')
    if not path:
        try:
            path = NODE_CLASSES[name]
        except KeyError:
            raise KeyError(f'unknown node {name!r}; known: {sorted(NODE_CLASSES)}') from None
    return name, path


def node_class(spec: str):
    """The Node subclass of a node spec (``'name'`` or ``'name=module:Class'``), imported."""
    _, path = split_spec(spec)
    module, _, cls = path.partition(':')
    return getattr(importlib.import_module(module), cls)


def replace_nodes(names: list[str], specs: list[str]) -> list[str]:
    """``names`` with each ``'name=module:Class'`` of ``specs`` put in place of its node: the
    node keeps its name and parameters, the class is the user's. ValueError, naming the spec,
    for a spec without ``=``, a name not in the set, or a class that cannot be imported."""
    out = list(names)
    plain = [split_spec(n)[0] for n in names]
    for spec in specs:
        name, _, path = spec.partition('=')
        module, _, cls = path.partition(':')
        if not name or not module or not cls:
            raise ValueError(f'--node {spec!r}: expected NAME=module:Class')
        if name not in plain:
            raise ValueError(f'--node {spec!r}: {name!r} is not a node of this mission '
                             f'(its nodes: {", ".join(plain)})')
        try:
            found = node_class(spec)
        except (ImportError, AttributeError) as exc:
            raise ValueError(f'--node {spec!r}: cannot import {path}: {exc}') from None
        if not isinstance(found, type):
            raise ValueError(f'--node {spec!r}: {path} is not a class')
        out[plain.index(name)] = spec
    return out
