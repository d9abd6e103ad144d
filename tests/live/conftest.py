"""Make ``live_support`` importable from these tests under any pytest import mode.

With ``--import-mode=importlib`` pytest does not put test directories on ``sys.path``;
the helpers module lives next to the tests, so add this directory once.
"""

from __future__ import annotations

import sys
from pathlib import Path

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)
