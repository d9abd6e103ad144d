"""The atlas: heat maps, distributions and who wins where, checked against the table."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from tests.sweep.helpers import write_sweep

from shellguide.cli import main
from shellguide.sweep import store
from shellguide.sweep.atlas import AtlasError, make_atlas


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> Path:
    tmp = tmp_path_factory.mktemp("atlas")
    sweep = write_sweep(
        tmp,
        {
            "pose": {"grid": {"joint2": ["pi/2", "pi"], "joint3": [0, "pi/4"]}},
            "push": [0, 90, 180],
            "method": ["dls", "jacobian_transpose"],
        },
        set={"duration": 0.06},
    )
    out = tmp / "out"
    assert main(["sweep", str(sweep), "--out", str(out), "--workers", "0", "--no-progress"]) == 0
    return out


def test_files_and_winners_match_the_table(swept: Path, tmp_path: Path) -> None:
    written, summary = make_atlas(
        swept, x="q0.joint2", y="push_deg", reduce="max", tie=0.0, out_dir=tmp_path,
        formats=("png",),
    )  # fmt: skip
    names = {p.name for p in written}
    tag = "max_psi_first_stroke_deg__q0.joint2__push_deg"
    assert {f"heatmap_{tag}.png", f"winners_{tag}.png", f"winners_{tag}.csv"} <= names
    assert "distribution_max_psi_first_stroke_deg.png" in names
    assert all(p.stat().st_size > 0 for p in written)
    rows = pq.read_table(swept / store.RESULTS).to_pylist()
    # the worst case over joint 3, per (joint 2, push), per method: recomputed here
    best: dict[tuple[float, float], dict[str, float]] = {}
    for r in rows:
        key = (r["q0.joint2"], r["push_deg"])
        cur = best.setdefault(key, {})
        value = r["max_psi_first_stroke_deg"]  # None: psi undefined (the link did not move)
        if value is not None:
            cur[r["method"]] = max(cur.get(r["method"], -math.inf), value)
    wins = {"dls": 0, "jacobian_transpose": 0}
    for values in best.values():
        lo = min(values.values(), default=math.inf)
        winners = [m for m, v in values.items() if v <= lo + 1e-12] if values else []
        if len(winners) == 1:
            wins[winners[0]] += 1
    csv = (tmp_path / f"winners_{tag}.csv").read_text().splitlines()
    assert csv[0] == "q0.joint2,push_deg,winner,dls,jacobian_transpose"
    assert len(csv) == 1 + len(best) == 1 + 2 * 3
    for m, k in wins.items():
        assert re.search(rf"\({m}\) \| {k} \|", summary), summary


def test_defaults_pick_two_numeric_axes(swept: Path) -> None:
    written, summary = make_atlas(swept, formats=("svg",))
    assert all(p.parent == swept / "atlas" for p in written)
    assert "(q0.joint2, q0.joint3)" in summary
    assert any(p.suffix == ".svg" for p in written)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"metric": "nope"}, r"--metric 'nope': not a numeric metric; valid: \[.*max_psi_deg"),
        ({"x": "q0.joint9"}, r"--x 'q0.joint9': not a parameter of this sweep; valid: \["),
        ({"methods": ["qp"]}, r"--methods \['qp'\]: not in this sweep"),
        ({"tie": 2.0}, r"--tie 2.0"),
    ],
)
def test_bad_requests(swept: Path, kwargs: dict, match: str) -> None:
    with pytest.raises(AtlasError, match=match):
        make_atlas(swept, **kwargs)


def test_cli_errors_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["atlas", str(tmp_path)]) == 2
    assert "not a sweep directory" in capsys.readouterr().err
    sweep = write_sweep(tmp_path, {"method": ["dls"]})
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "o"), "--workers", "0"]) == 0
    assert main(["atlas", str(tmp_path / "o")]) == 2
    assert "need two different axes with several values" in capsys.readouterr().err
