"""Figures for a paper (issue 11, items 4 and 12): styles per method, legend outside the data,
reversals and undefined psi marked, accelerations, deflections, every shell's psi, formats."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from tests.helpers import scenario_dict

from shellguide.cli import main
from shellguide.results import plots
from shellguide.scenarios.scenario import load_scenario
from shellguide.sim.runner import compare


@pytest.fixture
def figures(monkeypatch) -> dict[str, Any]:  # type: ignore[no-untyped-def]
    """The figures write_plots makes, by file stem, instead of files."""
    made: dict[str, Any] = {}

    def keep(fig: Any, base: Path, formats: Any, style: Any) -> list[Path]:
        made[base.name] = fig
        return []

    monkeypatch.setattr(plots, "save_figure", keep)
    return made


def _two_shells(write_scenario) -> Any:  # type: ignore[no-untyped-def]
    data = scenario_dict(duration=0.4)
    data["inputs"] = [
        {"shell": "link3", "direction": [1, 0, 0], "amplitude": 0.05, "frequency": 5},
        {"shell": "link5", "direction": [0, 1, 0], "amplitude": 0.02, "frequency": 5},
    ]
    data["inputs"][0]["start"] = 0.05
    data["methods"] = data["methods"][:2]
    sc = load_scenario(write_scenario(data))
    return sc, compare(sc)


def test_every_figure_and_its_content(write_scenario, figures) -> None:  # type: ignore[no-untyped-def]
    sc, results = _two_shells(write_scenario)
    plots.write_plots(Path("unused"), sc, results)
    assert set(figures) == {"psi", "joint_velocities", "joint_accelerations", "deflection"}
    psi = figures["psi"]
    assert [ax.get_ylabel() for ax in psi.axes] == [r"$\psi$ link3 [deg]", r"$\psi$ link5 [deg]"]
    lines = [
        ln for ln in psi.axes[0].get_lines() if ln.get_label() in ("dls", "jacobian_transpose")
    ]
    styles = {(ln.get_color(), str(ln.get_linestyle()), ln.get_marker()) for ln in lines}
    assert len(lines) == 2 and len(styles) == 2  # per method: colour, line style and marker
    legend = psi.legends[0]  # a figure legend, outside every axes
    labels = [t.get_text() for t in legend.get_texts()]
    assert {"hand reverses", "psi undefined (all methods)"} <= set(labels)
    # 5 Hz from 0.05 s on: the hand reverses at 0.1, 0.2, 0.3, 0.4 s (0.05 + (2k+1)/20)
    rev = plots.reversal_times(results["dls"].t, results["dls"].hand_move)
    assert np.allclose(rev, [0.101, 0.201, 0.301], atol=1.5e-3)
    # the undefined stretch before link3's start is shaded
    spans = [p for p in psi.axes[0].patches if p.get_label() == "psi undefined (all methods)"]
    assert spans and spans[0].get_x() == pytest.approx(0.0)
    acc = figures["joint_accelerations"].axes[0]
    limit = float(sc.robot.acceleration_limit[0])
    assert any(np.allclose(ln.get_ydata(), limit) for ln in acc.get_lines())
    assert [ax.get_ylabel() for ax in figures["deflection"].axes] == [
        "link3 |p| [mm]",
        "link5 |p| [mm]",
    ]


def test_accelerations_are_differences_of_the_commands(write_scenario) -> None:  # type: ignore[no-untyped-def]
    sc, results = _two_shells(write_scenario)
    r = results["dls"]
    acc = plots.accelerations(r, sc.spec.dt)
    assert np.allclose(acc[0], r.qdot[0] / sc.spec.dt)
    assert np.allclose(acc[5], (r.qdot[5] - r.qdot[4]) / sc.spec.dt)
    assert np.all(np.abs(acc) <= sc.robot.acceleration_limit * (1 + 1e-9))


def test_prismatic_joint_is_labelled_in_metres(tmp_path, write_scenario, figures) -> None:  # type: ignore[no-untyped-def]
    urdf = tmp_path / "slider.urdf"
    urdf.write_text(
        '<robot name="s"><link name="base"/><link name="carriage"/><link name="arm"/>'
        '<joint name="slide" type="prismatic"><parent link="base"/><child link="carriage"/>'
        '<axis xyz="1 0 0"/><limit lower="-1" upper="1" velocity="0.5" effort="1"/></joint>'
        '<joint name="turn" type="revolute"><parent link="carriage"/><child link="arm"/>'
        '<origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>'
        '<limit lower="-3" upper="3" velocity="1" effort="1"/></joint></robot>'
    )
    robot = tmp_path / "robot.yaml"
    robot.write_text(yaml.safe_dump({
        "urdf": str(urdf), "default_acceleration_limit": 5.0,
        "shells": [{"name": "arm", "link": "carriage", "point": [0, 0, 0.1], "axis": [0, 0, 1]}],
    }))  # fmt: skip
    data = scenario_dict(robot=str(robot), initial_q=[0, 0])
    data["inputs"] = [{"shell": "arm", "direction": [1, 0, 0], "amplitude": 0.02, "frequency": 2}]
    data["methods"] = data["methods"][:1]
    sc = load_scenario(write_scenario(data))
    plots.write_plots(Path("unused"), sc, compare(sc))
    labels = [ax.get_ylabel() for ax in figures["joint_velocities"].axes]
    assert labels[0] == "slide\n[m/s]"
    acc_labels = [ax.get_ylabel() for ax in figures["joint_accelerations"].axes]
    assert acc_labels[0] == "slide\n[m/s$^2$]"


def test_formats_and_size_from_the_command_line(write_scenario, tmp_path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "out"
    argv = ["run", str(write_scenario()), "--out", str(out), "--format", "svg"]
    assert main([*argv, "--figure-width", "3.5"]) == 0
    figures = sorted(p.name for p in (out / "short").iterdir() if p.suffix not in (".csv", ".json"))
    stems = ("deflection", "joint_accelerations", "joint_velocities", "psi")
    assert figures == [f"{stem}.svg" for stem in stems]
    assert 'width="252pt"' in (out / "short" / "psi.svg").read_text()  # 3.5 in, one column


def test_png_and_pdf_at_paper_resolution(write_scenario, tmp_path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setattr(plots, "PLOTS", {"psi": plots.plot_psi})
    sc = load_scenario(write_scenario())
    results = compare(sc, sc.methods[:1])
    written = plots.write_plots(tmp_path, sc, results, ("png", "pdf"), plots.PlotStyle(width=3.5))
    assert sorted(p.name for p in written) == ["psi.pdf", "psi.png"]
    png = (tmp_path / "psi.png").read_bytes()
    assert int.from_bytes(png[16:20], "big") == pytest.approx(3.5 * 300, abs=2)  # 300 dpi
    assert (tmp_path / "psi.pdf").read_bytes().startswith(b"%PDF")


def test_bad_format_is_exit_2(capsys, write_scenario, tmp_path) -> None:  # type: ignore[no-untyped-def]
    argv = ["run", str(write_scenario()), "--out", str(tmp_path / "o"), "--format", "png,gif"]
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert "unknown format 'gif'" in capsys.readouterr().err


def test_figures_colour_each_method_as_every_other_output_does(write_scenario, figures) -> None:  # type: ignore[no-untyped-def]
    from shellguide.core.style import METHOD_COLOURS, method_colours

    sc, results = _two_shells(write_scenario)
    plots.write_plots(Path("unused"), sc, results)
    by_label = {ln.get_label(): ln.get_color() for ln in figures["psi"].axes[0].get_lines()}
    assert by_label["dls"] == METHOD_COLOURS["dls"]
    # the same colour whatever the order or company of the methods
    assert method_colours(["sns", "dls"])["dls"] == method_colours(["dls"])["dls"]
    mine = method_colours(["mine", "theirs", "qp"])
    assert len(set(mine.values())) == 3 and mine["qp"] == METHOD_COLOURS["qp"]


def test_velocity_axes_fit_the_data_and_the_caption_names_what_is_left_out(
    write_scenario, figures
) -> None:  # type: ignore[no-untyped-def]
    sc, results = _two_shells(write_scenario)
    plots.write_plots(Path("unused"), sc, results)
    fig = figures["joint_velocities"]
    slow = 0
    for ax in fig.axes:
        j = sc.robot.joint_names.index(ax.get_ylabel().split("\n")[0])
        peak = max(float(np.max(np.abs(r.qdot[:, j]))) for r in results.values())
        limit = float(sc.robot.velocity_limit[j])
        if peak < limit / 1.5:  # a slow joint: its axis fits its data, not +-vmax
            slow += 1
            assert ax.get_ylim()[1] == pytest.approx(1.15 * peak)
            assert any("off scale" in t.get_text() for t in ax.texts)
    assert slow > 0
    texts = " ".join(t.get_text() for t in fig.texts)
    assert sc.name in texts and sc.robot.name in texts
    idle = [
        n
        for j, n in enumerate(sc.robot.joint_names)
        if max(float(np.max(np.abs(r.qdot[:, j]))) for r in results.values()) <= 1e-9
    ]
    for name in idle:
        assert name in texts
    assert len(fig.axes) == sc.robot.nq - len(idle)


def test_a_set_solver_relabels_the_method_in_table_and_legend(write_scenario, tmp_path) -> None:  # type: ignore[no-untyped-def]
    import json

    data = scenario_dict(duration=0.05)
    data["methods"] = [{"name": "qp", "controller": {"solver": "qp"}}, data["methods"][0]]
    path = write_scenario(data)
    out = tmp_path / "out"
    argv = ["compare", str(path), "--out", str(out), "--set", "methods[1].controller.solver=sdls"]
    assert main(argv) == 0
    (directory,) = [p for p in out.iterdir() if p.is_dir()]
    summary = json.loads((directory / "summary.json").read_text())
    assert summary["dls"]["solver"] == "sdls"
    assert summary["dls"]["label"].startswith("SDLS")


def test_the_physics_force_figure_honours_format_and_width(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from tests.physics.helpers import physics_dict, write

    data = physics_dict(duration=0.05, simulation="physics")
    data["methods"] = data["methods"][:1]
    path = write(tmp_path, data)
    argv = ["run", str(path), "--out", str(tmp_path / "p"), "--format", "svg"]
    assert main([*argv, "--figure-width", "3.5"]) == 0
    (directory,) = [p for p in (tmp_path / "p").iterdir() if p.is_dir()]
    (svg,) = directory.glob("force_*.svg")
    assert not list(directory.glob("force_*.png"))
    head = svg.read_text()[:2000]
    assert 'width="252pt"' in head  # 3.5 in x 72 pt
