"""GPS node 'gps_sensor': WGS84 fixes at the surface after the time to fix (``sensors.gps``).

Input (same tick): ``glider_truth_odom``; the antenna is out when the hull breaks the surface
(``SeawingParams.at_surface`` of the true depth and pitch). Output: ``glider_gps``
(``NavSatFix`` around the datum; status NO_FIX with NaN latitude/longitude/altitude while
submerged or before the fix) at ``rate_hz`` (1 Hz). Parameters: ``seed``, ``rate_hz``,
``datum_lat_deg``, ``datum_lon_deg``, ``noise_scale`` (0 = exact fixes), ``gps.<field>``
(``GpsParams``), ``faults.no_fix_s``
(injected denial windows [start_s, end_s, ...]: no fix inside them even at the surface, and the
time to fix starts again after each).
"""
from __future__ import annotations

from typing import Any

import numpy as np

from glider_msgs_py import convert, topics
from glider_msgs_py.geodesy import Datum
from glider_msgs_py.lockstep import LockstepNode
from glider_msgs_py.runtime import run_node
from glider_msgs_py.seeding import node_rng
from glider_msgs_py.stamps import NS_PER_S

from .fault_params import declare_windows
from .node_params import check_unknown, declare, declare_fields
from .seawing import SeawingParams
from .sensors.gps import Gps, GpsParams
from .truth_inputs import TruthReader


class GpsNode(LockstepNode):
    """Lockstep node 'gps_sensor' (see glider_msgs_py.node_set)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(kwargs.pop('node_name', topics.GPS), **kwargs)
        seed = declare(self, 'seed', 1)
        try:
            self.datum = Datum(declare(self, 'datum_lat_deg', 59.9), declare(self, 'datum_lon_deg', 10.7))
        except ValueError as exc:
            raise ValueError(f'{self.get_name()}: parameters datum_lat_deg/datum_lon_deg: {exc}') from None
        params = declare_fields(self, GpsParams(), 'gps.').scaled(declare(self, 'noise_scale', 1.0))
        self.denied = declare_windows(self, 'no_fix_s')
        check_unknown(self, ('gps.', 'faults.'))
        rate = self.rate_parameter('rate_hz', topics.TOPICS['glider_gps'].rate_hz)
        self.gps = Gps(1, rate, params, node_rng(seed, topics.GPS))
        self.vehicle = SeawingParams()
        self.truth = TruthReader(self)
        self.add_input('glider_truth_odom')
        self.add_output('glider_gps', rate)
        self.add_step(rate, self.step, inputs=['glider_truth_odom'], outputs=['glider_gps'])

    def step(self, t_ns: int, inputs: dict[str, Any]) -> dict[str, Any]:
        odom = self.truth.odom(inputs['glider_truth_odom'])
        if odom is None:
            return {'glider_gps': convert.navsatfix_msg(None, self.datum)}
        pos, euler = odom[0], odom[1]
        up = np.atleast_1d(self.vehicle.at_surface(pos[2], euler[1]))
        if self.denied.windows and self.denied.active(t_ns / NS_PER_S):
            self.counters['fault.denied_samples'] += 1
            up = np.zeros_like(up)   # the receiver sees no sky: as if submerged
        fix, meas = self.gps.measure(pos[None], up)
        position = meas[0] if fix[0] else None
        return {'glider_gps': convert.navsatfix_msg(position, self.datum, self.gps.horizontal_std_m,
                                                    self.gps.vertical_std_m)}


def main(args: list[str] | None = None) -> int:
    """Run the node alone (console script ``gps_sensor``)."""
    return run_node(GpsNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
