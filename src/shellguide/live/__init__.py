"""Live operation: the controller against a robot at a fixed rate, with watchdogs.

* :mod:`~shellguide.live.wire_protocol`: the versioned binary UDP message layout;
* :mod:`~shellguide.live.driver`: the driver interface; :mod:`~shellguide.live.udp` and
  :mod:`~shellguide.live.simdriver` its two implementations, :mod:`~shellguide.live.simrobot`
  the simulated robot process;
* :mod:`~shellguide.live.live_loop`: the fixed-rate loop; :mod:`~shellguide.live.conditioning`,
  :mod:`~shellguide.live.singularity`: braking, filters, singularity scaling;
* :mod:`~shellguide.runtime.stats`, :mod:`~shellguide.live.csvlog`: what it measures and logs.

See docs/live.md.
"""

from shellguide.live.driver import Driver, DriverState
from shellguide.live.live_config import LiveSettings, load_live_config
from shellguide.live.live_loop import LiveLoop
from shellguide.live.wire_protocol import Layout

__all__ = ["Driver", "DriverState", "Layout", "LiveLoop", "LiveSettings", "load_live_config"]
