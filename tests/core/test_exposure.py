"""The exposure warning shared by ``shellguide view`` and ``shellguide live``."""

from __future__ import annotations

from shellguide.core.exposure import exposure_warning, is_loopback
from shellguide.view.server import exposure_warning as view_warning


def test_loopback_hosts() -> None:
    assert is_loopback("127.0.0.1") and is_loopback("localhost") and is_loopback("::1")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.4")
    assert not is_loopback("robot.lab")  # a name may resolve anywhere: warn


def test_one_line_and_views_wording_kept() -> None:
    assert exposure_warning("x", "w", "127.0.0.1", "c") is None
    assert exposure_warning("x", "w", "0.0.0.0", "can do c") == (
        "x: warning: listening on w: anyone who can reach this address can do c; use it only "
        "on a network you trust (default: 127.0.0.1)"
    )
    text = view_warning("0.0.0.0")
    assert text is not None and "\n" not in text
    assert text.startswith("shellguide view: warning: listening on 0.0.0.0: anyone who can")
    assert "in --live mode, drive the simulated controller" in text
