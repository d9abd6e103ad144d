"""``simulation: physics`` / ``--physics`` through the CLI: same outputs plus forces."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from tests.physics.helpers import physics_dict, write

from shellguide.cli import main


def _header(path: Path) -> list[str]:
    return path.read_text().splitlines()[0].split(",")


def test_physics_flag_writes_the_same_outputs_plus_forces(capsys, tmp_path: Path) -> None:
    data = physics_dict(duration=0.05, simulation="kinematic")
    data["methods"] = data["methods"][:2]
    path = write(tmp_path, data)
    kin_argv = ["compare", str(path), "--out", str(tmp_path / "k"), "--no-plots"]
    assert main(kin_argv) == 0
    kin_out = capsys.readouterr().out
    assert main(["compare", str(path), "--out", str(tmp_path / "p"), "--physics"]) == 0
    out = capsys.readouterr().out
    assert "physics (force the person spends)" in out and "mean F [N]" in out
    assert "physics (force" not in kin_out
    kin, phys = tmp_path / "k" / "phys", tmp_path / "p" / "phys"
    for m in ("dls", "jacobian_transpose"):
        k_cols, p_cols = _header(kin / f"timeseries_{m}.csv"), _header(phys / f"timeseries_{m}.csv")
        assert set(k_cols) < set(p_cols)
        assert {"hand_force_link3", "person_power", "stop_share_link3", "qvel_joint1"} <= set(
            p_cols
        )
        assert not any(c.startswith("hand_force") for c in k_cols)
        assert (phys / f"force_{m}.png").stat().st_size > 1000
        rows = np.loadtxt(
            phys / f"timeseries_{m}.csv",
            delimiter=",",
            skiprows=1,
            usecols=range(len(p_cols) - 2),
            ndmin=2,
        )
        assert rows.shape[0] == 50 and np.all(
            np.isfinite(rows[:, p_cols.index("hand_force_link3")])
        )
    summary = json.loads((phys / "summary.json").read_text())
    for s in summary.values():
        assert s["simulation"] == "physics"
        assert s["hand_force_rms_n"] >= s["hand_force_mean_n"] > 0
        assert s["hand_force_max_n"] >= s["hand_force_rms_n"]
        assert "person_work_j" in s and "stop_time_share" in s and "max_psi_deg" in s
    assert (phys / "psi.png").exists() and (phys / "joint_velocities.png").exists()


def test_simulation_field_selects_physics(capsys, tmp_path: Path) -> None:
    path = write(tmp_path, physics_dict(duration=0.02))
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--no-plots"]) == 0
    summary = json.loads((tmp_path / "o" / "phys" / "summary.json").read_text())
    assert summary["dls"]["simulation"] == "physics"
    assert "mean F [N]" in capsys.readouterr().out


def test_diverging_runs_are_reported_and_the_others_kept(capsys, tmp_path: Path) -> None:
    data = physics_dict(duration=0.1, physics={"hand": {"stiffness": 1e9}})
    path = write(tmp_path, data)
    assert main(["compare", str(path), "--out", str(tmp_path / "o"), "--no-plots"]) == 0
    out = capsys.readouterr().out
    assert out.count("simulation stopped:") == 3
    summary = json.loads((tmp_path / "o" / "phys" / "summary.json").read_text())
    assert sorted(summary) == ["dls", "jacobian_transpose", "qp"]
    assert all(s["diverged"] for s in summary.values())


def test_unreachable_path_is_reported_as_time_at_the_stop(capsys, tmp_path: Path) -> None:
    paths = {
        "link3": {"type": "straight", "direction": [0, 1, 0], "distance": 3.0, "duration": 0.05}
    }
    path = write(tmp_path, physics_dict(duration=0.2, physics={"paths": paths}))
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--no-plots"]) == 0
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if "at its stop" in x)
    assert line.startswith("phys/dls: shell link3 at its stop for ") and line.endswith(
        "% of the run"
    )
