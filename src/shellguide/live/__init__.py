"""Live operation: the controller against a robot at a fixed rate, with watchdogs.

* :mod:`~shellguide.live.protocol`: the versioned binary UDP message layout;
* :mod:`~shellguide.live.driver`: the driver interface; :mod:`~shellguide.live.udp` and
  :mod:`~shellguide.live.simdriver` its two implementations, :mod:`~shellguide.live.simrobot`
  the simulated robot process;
* :mod:`~shellguide.live.loop`: the fixed-rate loop; :mod:`~shellguide.live.conditioning`,
  :mod:`~shellguide.live.singularity`: braking, filters, singularity scaling;
* :mod:`~shellguide.live.stats`, :mod:`~shellguide.live.csvlog`: what it measures and logs.

See docs/live.md.
"""

from shellguide.live.config import LiveSettings, load_live_config
from shellguide.live.driver import Driver, DriverState
from shellguide.live.loop import LiveLoop
from shellguide.live.protocol import Layout

__all__ = ["Driver", "DriverState", "Layout", "LiveLoop", "LiveSettings", "load_live_config"]
