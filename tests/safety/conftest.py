"""Every safety property runs against both engines (issue 24): the compiled one (the default,
:mod:`shellguide.engine`) and the Python reference. Controllers read the default engine from
``$SHELLGUIDE_ENGINE`` when their configuration is made, so a configuration built at import
time keeps the default (compiled)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest


@pytest.fixture(autouse=True, params=["compiled", "python"])
def engine(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> Iterator[str]:
    """The engine this run of the test uses by default."""
    monkeypatch.setenv("SHELLGUIDE_ENGINE", request.param)
    yield request.param
