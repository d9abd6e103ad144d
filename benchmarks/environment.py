"""The benchmark's environment record: versions, BLAS kernel, OpenBLAS variables, load."""

from __future__ import annotations

import importlib.metadata
import os
import platform
import sys
from typing import Any

import numpy as np

__all__ = ["environment"]


def environment() -> dict[str, Any]:
    """Versions, BLAS kernel in use (threadpoolctl) and the OpenBLAS variables."""
    import threadpoolctl

    def version(dist: str) -> str:
        try:
            return importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            return "not installed"

    return {
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "cpu_count": os.cpu_count(),
        "load_average": os.getloadavg(),
        "numpy": np.__version__,
        **{
            name: version(name)
            for name in (
                "pin",
                "daqp",
                "proxsuite",
                "osqp",
                "quadprog",
                "qpsolvers",
                "mink",
                "mujoco",
                "pin-pink",
            )
        },
        "blas": [
            {k: info.get(k) for k in ("internal_api", "version", "architecture", "num_threads")}
            for info in threadpoolctl.threadpool_info()
        ],
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
        "OPENBLAS_L2_SIZE": os.environ.get("OPENBLAS_L2_SIZE"),
    }
