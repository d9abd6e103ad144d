"""Runtime plumbing shared by the fixed-rate loops (``live``, ``view --live``) and the
long-running commands (``sweep``, ``sim-robot``, ``view``): waiting for a tick, real-time
priority, and signal handlers that are restored when the block ends.

* :mod:`shellguide.runtime.timing`: ``wait_until`` (sleep, then busy-wait), the timer slack,
  ``set_fifo`` (SCHED_FIFO for a thread) and ``set_scheduling`` (priority and CPU affinity);
* :mod:`shellguide.runtime.signals`: ``handle_signals`` (install handlers for a block, restore
  what they replaced), ``StopRequest`` and ``stop_on_signals`` (Ctrl-C/SIGTERM ask to stop).
"""
