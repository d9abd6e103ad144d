"""The atlas: heat maps, distributions and who wins where, checked against the table."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import yaml
from tests.sweep.helpers import SCENARIOS, write_sweep

from shellguide.cli import main
from shellguide.model.robot_file import load_yaml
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


def _ramp_sweep(tmp: Path) -> Path:
    """A sweep of ramp inputs: no stroke reverses, so no ``max_psi_first_stroke_deg``."""
    scenario = load_yaml(SCENARIOS / "paper_trajectory1.yaml")
    scenario["robot"] = str((SCENARIOS / scenario["robot"]).resolve())
    scenario["inputs"] = [{"shell": "link3", "direction": [1, 0, 0], "type": "ramp", "speed": 0.05}]
    path = tmp / "ramp.yaml"
    path.write_text(yaml.safe_dump(scenario))
    axes = {"push": [0, 90, 180], "controller.damping": [0.01, 0.1], "method": ["dls", "qp"]}
    return write_sweep(tmp, axes, scenario=str(path), set={"duration": 0.05})


def _svg_text(path: Path) -> str:
    return path.read_text()


def test_ramp_sweep_gets_a_metric_it_has_units_and_a_legend_of_winners(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Issue 22 item 8: 'not a numeric metric' before; axes without units; every method in the
    winners legend whether it won or not."""
    import matplotlib

    monkeypatch.setitem(matplotlib.rcParams, "svg.fonttype", "none")  # text stays text
    out = tmp_path / "out"
    argv = ["sweep", str(_ramp_sweep(tmp_path)), "--out", str(out), "--workers", "0"]
    assert main([*argv, "--no-progress"]) == 0
    table = pq.read_table(out / store.RESULTS)
    assert table.column("max_psi_first_stroke_deg").null_count == table.num_rows
    capsys.readouterr()
    assert main(["atlas", str(out), "--format", "svg"]) == 0
    printed = capsys.readouterr().out
    metric = "max_psi_moving_deg"  # the first default with a value
    assert printed.startswith(f"{metric} (max over the other axes)")
    tag = f"{metric}__push_deg__controller.damping"
    heat = _svg_text(out / "atlas" / f"heatmap_{tag}.svg")
    assert "push_deg [deg]" in heat and f"{metric} [deg]" in heat
    csv = (out / "atlas" / f"winners_{tag}.csv").read_text().splitlines()[1:]
    winners = {line.split(",")[2] for line in csv}
    labels = {"dls": "damped least squares (eq. 9)", "qp": "QP, direction-keeping (default)"}
    legend = _svg_text(out / "atlas" / f"winners_{tag}.svg")
    for method, text in labels.items():
        assert (text in legend) == (method in winners), (method, winners)
    assert ("tie (within" in legend) == any("+" in w for w in winners)


def test_a_metric_without_values_is_refused_naming_the_ones_with(tmp_path: Path) -> None:
    out = tmp_path / "out"
    argv = ["sweep", str(_ramp_sweep(tmp_path)), "--out", str(out), "--workers", "0"]
    assert main([*argv, "--no-progress"]) == 0
    with pytest.raises(AtlasError, match=r"no cell of this sweep has a value; valid: \["):
        make_atlas(out, metric="max_psi_first_stroke_deg")


def test_units_of_columns() -> None:
    from shellguide.sweep.units import label

    assert label("q0.joint2") == "q0.joint2 [rad]"
    assert label("push_deg") == "push_deg [deg]"
    assert label("inputs.0.frequency") == "inputs.0.frequency [Hz]"
    assert label("peak_link_speed_m_s") == "peak_link_speed_m_s [m/s]"
    assert label("max_spring_force_by_shell_n.link3") == "max_spring_force_by_shell_n.link3 [N]"
    assert label("controller.damping") == "controller.damping"
    assert label("limit_active_share") == "limit_active_share"
