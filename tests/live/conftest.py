"""Every live test runs with the tests' shared key in the environment (both sides read it)."""

from __future__ import annotations

import pytest
from tests.live.support import KEY

from shellguide.live.auth import KEY_ENV


@pytest.fixture(autouse=True)
def _shared_key(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(KEY_ENV, KEY)
