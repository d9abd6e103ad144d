"""Sweeps and the intuitiveness atlas (docs/sweeps.md).

* :mod:`~shellguide.sweep.spec`: sweep files and their validation (:func:`load_sweep`);
* :mod:`~shellguide.sweep.plan`, :mod:`~shellguide.sweep.axes`: cells as scenario overrides;
* :mod:`~shellguide.sweep.worker`: running a cell (one row of the result table);
* :mod:`~shellguide.sweep.engine`: in-process, Dask ``LocalCluster`` or ``--scheduler``;
* :mod:`~shellguide.sweep.store`: incremental Parquet parts, ``--resume``, the final tables;
* :mod:`~shellguide.sweep.estimate`: ``--dry-run``'s time estimate;
* :mod:`~shellguide.sweep.atlas`: heat maps, distributions, which method wins where.
"""

from shellguide.sweep.plan import Cell, SweepPlan
from shellguide.sweep.spec import load_sweep

__all__ = ["Cell", "SweepPlan", "load_sweep"]
