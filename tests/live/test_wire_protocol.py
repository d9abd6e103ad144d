"""The version-2 message layout: round trips, signatures, and every bad datagram named."""

from __future__ import annotations

import math
import struct

import pytest

from shellguide.live import wire_protocol as proto

KEY = b"0123456789abcdef-test-key"
LAYOUT = proto.Layout(5, 5, (3, 3), KEY)
Q = [0.1, 0.2, 0.3, 0.4, 0.5]


def _state(**kw: object) -> bytes:
    args: dict[str, object] = {
        "session": 7, "seq": 42, "stamp": 12.5, "q": Q, "qdot": [0.0] * 5,
        "readings": [0.01, 0.0, 0.02, 0.0, -0.01, 0.0], "reading_stamps": [12.4, 12.5],
    }  # fmt: skip
    args.update(kw)
    return LAYOUT.encode_state(**args)  # type: ignore[arg-type]


def _recrc(data: bytes) -> bytes:
    """Re-sign an altered message: only the alteration makes it invalid."""
    return data[: -proto.TAG_SIZE] + proto.sign(KEY, data[: -proto.TAG_SIZE])


def test_state_round_trip_and_documented_size() -> None:
    data = _state(flags=proto.STATE_HALT)
    # header 32 + counts 8 + (5 + 5 + 6) doubles + 2 int64 stamps + tag 16
    assert len(data) == LAYOUT.state_size == 32 + 8 + 16 * 8 + 2 * 8 + 16
    s = LAYOUT.decode_state(data)
    assert (s.session, s.seq, s.halt) == (7, 42, True)
    assert s.q == tuple(Q) and s.readings == (0.01, 0.0, 0.02, 0.0, -0.01, 0.0)
    assert s.stamp == pytest.approx(12.5) and s.reading_stamps == pytest.approx((12.4, 12.5))
    assert data[:4] == b"SGLV" and struct.unpack_from("<HH", data, 4) == (2, proto.STATE)


def test_command_round_trip() -> None:
    data = LAYOUT.encode_command(3, 9, 1.0, 42, [0.5, -0.5, 0, 0, 1], proto.FLAG_BRAKING)
    assert len(data) == LAYOUT.command_size == 32 + 16 + 5 * 8 + 16
    c = LAYOUT.decode_command(data)
    assert (c.session, c.seq, c.ack_seq, c.flags) == (3, 9, 42, proto.FLAG_BRAKING)
    assert c.qdot == (0.5, -0.5, 0.0, 0.0, 1.0)


@pytest.mark.parametrize(
    ("make", "kind"),
    [
        (lambda d: d[:20], "short"),
        (lambda d: d + bytes(proto.MAX_DATAGRAM), "oversized"),
        (lambda d: _recrc(b"ABCD" + d[4:]), "magic"),
        (lambda d: _recrc(d[:4] + struct.pack("<H", 1) + d[6:]), "version"),
        (lambda d: _recrc(d[:6] + struct.pack("<H", proto.COMMAND) + d[8:]), "type"),
        (lambda d: d[:50] + bytes([d[50] ^ 1]) + d[51:], "auth"),
        (lambda d: d[:-1] + bytes([d[-1] ^ 1]), "auth"),
        (
            lambda d: proto.Layout(5, 5, (3, 3), b"another key of 16+ bytes").encode_state(
                7, 42, 12.5, Q, [0.0] * 5, [0.0] * 6, [12.4, 12.5]
            ),
            "auth",
        ),
        (lambda d: _recrc(d[: -proto.TAG_SIZE] + bytes(8) + d[-proto.TAG_SIZE :]), "length"),
        (
            lambda d: proto.Layout(6, 6, (3, 3), KEY).encode_state(
                1, 1, 0, [0] * 6, [0] * 6, [0] * 6, [0, 0]
            ),
            "layout",
        ),
        (lambda d: _recrc(d[:40] + struct.pack("<d", math.inf) + d[48:]), "nonfinite"),
    ],
)
def test_bad_state_is_named(make, kind: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(proto.DecodeError) as err:
        LAYOUT.decode_state(make(_state()))
    assert err.value.kind == kind


def test_other_counts_are_a_layout_error() -> None:
    three_shells = proto.Layout(5, 5, (3, 3, 1), KEY)
    data = three_shells.encode_state(1, 1, 0, Q, [0] * 5, [0] * 7, [0] * 3)
    with pytest.raises(proto.DecodeError) as err:
        LAYOUT.decode_state(data)
    assert err.value.kind == "layout"
    assert "counts (5, 5, 7, 3)" in str(err.value)


def test_nonfinite_reading_passes_nonfinite_stamp_is_ancient() -> None:
    s = LAYOUT.decode_state(_state(readings=[math.nan] * 6, reading_stamps=[math.nan, 1.0]))
    assert all(math.isnan(r) for r in s.readings)
    assert s.reading_stamps[0] < -1e9  # a reading with an invalid stamp is stale


def test_command_with_nonfinite_qdot_rejected_and_wrong_joint_count() -> None:
    data = proto.encode_command(1, 1, 0.0, 0, [0.0] * 5, key=KEY)
    bad = _recrc(data[:48] + struct.pack("<d", math.nan) + data[56:])
    with pytest.raises(proto.DecodeError, match="non-finite"):
        proto.decode_command(bad, KEY)
    with pytest.raises(proto.DecodeError) as err:
        proto.decode_command(data)  # signed with KEY, checked without it
    assert err.value.kind == "auth"
    with pytest.raises(proto.DecodeError) as err:
        LAYOUT.decode_command(proto.encode_command(1, 1, 0.0, 0, [0.0] * 4, key=KEY))
    assert err.value.kind == "layout"


def test_encode_checks_lengths() -> None:
    with pytest.raises(ValueError, match="q must hold 5 numbers"):
        _state(q=[0.0] * 4)
