"""examples/udp_robot_client.py implements docs/live.md's layout independently: it must agree
byte for byte with shellguide's codec."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

from shellguide.live.wire_protocol import FLAG_FINAL, Layout

KEY = b"example-test-key-0123456789"
EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "udp_robot_client.py"


def _example():  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location("udp_robot_client", EXAMPLE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["udp_robot_client"] = module
    spec.loader.exec_module(module)
    return module


def test_example_state_decodes_with_shellguide() -> None:
    ex = _example()
    readings = [[0.01, 0.0, 0.0], [0.0, 0.02, 0.1]]
    data = ex.encode_state(9, 17, [0.1] * 5, [0.2] * 5, readings, True, key=KEY)
    s = Layout(5, 5, (3, 3), KEY).decode_state(data)
    assert (s.session, s.seq, s.halt) == (9, 17, True)
    assert s.readings == (0.01, 0.0, 0.0, 0.0, 0.02, 0.1) and s.qdot == (0.2,) * 5


def test_example_decodes_shellguide_commands_and_rejects_bad_ones() -> None:
    ex = _example()
    layout = Layout(5, 5, (3, 3), KEY)
    data = layout.encode_command(4, 3, 1.0, 17, [0.5, 0, 0, 0, -1], FLAG_FINAL)
    assert ex.decode_command(data, 5, KEY) == (4, 3, FLAG_FINAL, [0.5, 0.0, 0.0, 0.0, -1.0])
    assert ex.decode_command(data[:-1] + bytes([data[-1] ^ 1]), 5, KEY) is None  # tag
    assert ex.decode_command(data, 5, b"another key, 16 bytes or more") is None
    assert ex.decode_command(data, 6, KEY) is None  # other robot
    nan = layout.encode_command(4, 3, 1.0, 17, [math.nan] * 5)
    assert ex.decode_command(nan, 5, KEY) is None
