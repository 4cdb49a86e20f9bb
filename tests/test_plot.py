"""``cosim plot``: reading results back, panel selection, PNG output (size, determinism), bad input."""

from __future__ import annotations

import struct
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT

from cosim.analysis.plot import figure, panels, plot_result
from cosim.cli import main
from cosim.master import Result
from cosim.results import ResultFileError, load_result, write_csv, write_npz

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def synthetic(names: list[str], units: list[str] | None = None, n: int = 401) -> Result:
    """A result with known columns: column k is sin((k + 1) t) + k on t ∈ [0, 2]."""
    t = np.linspace(0.0, 2.0, n)
    values = np.column_stack([np.sin((k + 1) * t) + k for k in range(len(names))])
    return Result(t, names, units or [""] * len(names), values, 0.0, n - 1, 0)


TELEOP = [
    ("master.x_m", "m"),
    ("slave.x_s", "m"),
    ("master.v_m", "m/s"),
    ("slave.v_s", "m/s"),
    ("operator.F_h", "N"),
    ("environment.F_e", "N"),
    ("environment.M_e", "kg"),  # matches no panel: not drawn
    ("controller.e", "m"),
    ("controller.theta_hat[1]", ""),
    ("controller.theta_hat[2]", ""),
    ("controller.V", ""),
]


def png_size(path) -> tuple[int, int]:
    """Width and height from the IHDR chunk (the first chunk after the signature)."""
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_results_read_back_exactly(tmp_path):
    """CSV (%.17g) and npz give back the written names, units and values bit for bit."""
    r = synthetic([n for n, _ in TELEOP], [u for _, u in TELEOP])
    for path in (write_csv(r, tmp_path / "r.csv"), write_npz(r, tmp_path / "r.npz")):
        back = load_result(path)
        assert back.names == r.names and back.units == r.units
        np.testing.assert_array_equal(back.time, r.time)
        np.testing.assert_array_equal(back.values, r.values)
        np.testing.assert_array_equal(back["slave.v_s"], r["slave.v_s"])


def test_teleop_panels_and_png(tmp_path):
    """One unit per axis (e in m and v_s − v_m in m/s on two panels), the transparency differences x_s − x_m and
    F_h − F_e on panels of their own, one line per matching column, the differences computed."""
    r = synthetic([n for n, _ in TELEOP], [u for _, u in TELEOP])
    csv = write_csv(r, tmp_path / "teleop.csv")
    table = load_result(csv)
    got = [(p.title, [c.label for c in p.curves]) for p in panels(table)]
    assert got == [
        ("positions", ["master.x_m", "slave.x_s"]),
        ("velocities", ["master.v_m", "slave.v_s"]),
        ("forces", ["operator.F_h", "environment.F_e"]),
        ("difference x_s − x_m", ["x_s − x_m"]),
        ("difference F_h − F_e", ["F_h − F_e"]),
        ("tracking error [m]", ["controller.e"]),
        ("tracking error [m/s]", ["v_s − v_m"]),
        ("parameter estimates", ["controller.theta_hat[1]", "controller.theta_hat[2]"]),
        ("Lyapunov value V(t)", ["controller.V"]),
    ]
    fig = figure(table)
    assert len(fig.axes) == 9
    assert [len(ax.get_lines()) for ax in fig.axes] == [2, 2, 2, 1, 1, 1, 1, 2, 1]
    t = r.time
    # synthetic column k is sin((k + 1) t) + k: x_m 0, x_s 1, v_m 2, v_s 3, F_h 4, F_e 5
    expected = {
        3: np.sin(2 * t) + 1 - np.sin(t),
        4: np.sin(5 * t) + 4 - np.sin(6 * t) - 5,
        6: np.sin(4 * t) + 3 - np.sin(3 * t) - 2,
    }
    for axis, y in expected.items():
        np.testing.assert_allclose(fig.axes[axis].get_lines()[0].get_ydata(), y, rtol=0, atol=1e-15)
    assert [ax.get_ylabel() for ax in fig.axes[:7]] == ["[m]", "[m/s]", "[N]", "[m]", "[N]", "[m]", "[m/s]"]

    png = tmp_path / "teleop.png"
    assert main(["plot", str(csv), "--out", str(png)]) == 0
    # 11 in wide, 0.8 + 2.3 in per panel, 100 dpi
    assert png_size(png) == (1100, round(100 * (0.8 + 2.3 * 9)))


def test_same_data_same_png_bytes(tmp_path):
    """The CSV and the npz of one result plot to identical bytes (no timestamp, no version)."""
    r = synthetic([n for n, _ in TELEOP], [u for _, u in TELEOP])
    a = plot_result(load_result(write_csv(r, tmp_path / "r.csv")), tmp_path / "a.png", title="t")
    b = plot_result(load_result(write_npz(r, tmp_path / "r.npz")), tmp_path / "b.png", title="t")
    assert a.read_bytes() == b.read_bytes()
    assert b"Software" not in a.read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "b.png", "r.csv", "r.npz", "r.units.json"]  # no temp


def test_joint_space_tracking_is_computed_from_q_and_q_d():
    """Without a recorded e, the tracking panel shows q[i] − q_d[i]."""
    names = ["plant.q[1]", "plant.q[2]", "trajectory.q_d[1]", "trajectory.q_d[2]", "controller.tau[1]"]
    r = synthetic(names)
    chosen = {p.key: p for p in panels(r)}
    assert list(chosen) == ["positions", "control", "tracking"]
    assert [c.label for c in chosen["tracking"].curves] == ["q[1] − q_d[1]", "q[2] − q_d[2]"]
    np.testing.assert_array_equal(chosen["tracking"].curves[1].y, r["plant.q[2]"] - r["trajectory.q_d[2]"])


def test_no_known_signal_plots_every_column(tmp_path):
    r = synthetic(["a.foo", "b.bar", "b.baz[2]"])
    fig = figure(r)
    assert len(fig.axes) == 1 and len(fig.axes[0].get_lines()) == 3
    csv = write_csv(r, tmp_path / "other.csv")
    assert main(["plot", str(csv)]) == 0
    assert png_size(tmp_path / "other.png") == (1100, round(100 * (0.8 + 2.3)))


def _bad_files(tmp_path):
    notes = tmp_path / "notes.csv"
    notes.write_text("hello, world\n1,2\n")
    ragged = tmp_path / "ragged.csv"
    ragged.write_text("time [s],a.x [m],a.y\n0,1,2\n0.1,1\n")
    backwards = tmp_path / "backwards.csv"
    backwards.write_text("time [s],a.x [m]\n0,1\n0.2,1\n0.1,1\n")
    empty = tmp_path / "empty.csv"
    empty.write_text("time [s],a.x [m]\n")
    fake = tmp_path / "fake.npz"
    fake.write_bytes(b"not a zip file at all")
    partial = tmp_path / "partial.npz"
    np.savez(partial, time=np.arange(3.0))
    text = tmp_path / "r.txt"
    text.write_text("time [s],a.x\n0,1\n")
    return {
        "missing": (tmp_path / "nope.csv", "<file>"),
        "not a result": (notes, "<header>"),
        "ragged rows": (ragged, "<data>"),
        "time not increasing": (backwards, "time"),
        "no rows": (empty, "<data>"),
        "npz not a zip": (fake, "<file>"),
        "npz without values": (partial, "values"),
        "wrong suffix": (text, "<file>"),
    }


@pytest.mark.parametrize(
    "case",
    [
        "missing",
        "not a result",
        "ragged rows",
        "time not increasing",
        "no rows",
        "npz not a zip",
        "npz without values",
        "wrong suffix",
    ],
)
def test_bad_result_files_give_one_line_and_status_2(tmp_path, capsys, case):
    path, field = _bad_files(tmp_path)[case]
    with pytest.raises(ResultFileError):
        load_result(path)
    assert main(["plot", str(path), "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"cosim: error: {path}: {field}: expected"), err
    assert not (tmp_path / "x.png").exists()


def test_bad_input_through_the_console_script_has_no_traceback(tmp_path):
    notes = tmp_path / "notes.csv"
    notes.write_text("just some text\n")
    out = subprocess.run(
        [sys.executable, "-m", "cosim", "plot", str(notes)], capture_output=True, text=True, cwd=ROOT, timeout=120
    )
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and "Traceback" not in out.stderr
    assert f"{notes}: <header>: expected" in out.stderr
    assert not notes.with_suffix(".png").exists()


def test_unwritable_output_gives_one_line_and_status_2(tmp_path, capsys):
    csv = write_csv(synthetic(["a.foo"]), tmp_path / "r.csv")
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["plot", str(csv), "--out", str(blocker / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("cosim: error: ") and "--out: expected a writable path" in err
    assert main(["plot", str(csv), "--out", str(tmp_path / "x.jpg")]) == 2
    assert f"{tmp_path / 'x.jpg'}: --out: expected a .png file name, got '.jpg'" in capsys.readouterr().err


def test_reference_dashed_in_its_signals_colour_and_log_scale_for_a_decaying_v(tmp_path):
    """q_d[1] is dashed in q[1]'s colour; a V that falls by more than three decades gets a log axis."""
    r = synthetic(["plant.q[1]", "trajectory.q_d[1]", "plant.q[2]", "trajectory.q_d[2]", "controller.V"])
    r.values[:, 4] = np.exp(-10 * r.time)  # falls by e^-20 over the run
    fig = figure(r)
    lines = fig.axes[0].get_lines()
    assert [ln.get_linestyle() for ln in lines] == ["-", "--", "-", "--"]
    assert lines[0].get_color() == lines[1].get_color() != lines[2].get_color() == lines[3].get_color()
    assert fig.axes[-1].get_yscale() == "log"
    r.values[:, 4] = 1.0 + r.time  # does not decay: linear
    assert figure(r).axes[-1].get_yscale() == "linear"


def test_true_values_dotted_under_their_estimates_and_jumps_marked():
    """A truth (given, or a recorded X_star[k]) is dotted in its estimate's colour in the estimates panel, with the
    value given (a number is held over the run); every panel marks the parameter jumps at their times."""
    r = synthetic(
        ["plant.q[1]", "controller.theta_hat[1]", "controller.theta_hat[2]", "controller.theta_star[2]"], n=201
    )
    jumps = np.where(r.time < 1.0, 2.0, 3.0)
    fig = figure(r, truths={"controller.theta_hat[1]": jumps}, events=[0.5, 1.5])
    estimates = next(ax for ax in fig.axes if ax.get_title(loc="left") == "parameter estimates")
    lines = {ln.get_label(): ln for ln in estimates.get_lines()}
    for k in (1, 2):
        hat, true = lines[f"controller.theta_hat[{k}]"], lines[f"_true controller.theta_hat[{k}]"]
        assert true.get_linestyle() == ":" and hat.get_linestyle() == "-"
        assert true.get_color() == hat.get_color() and true.get_zorder() < hat.get_zorder()
    np.testing.assert_array_equal(lines["_true controller.theta_hat[1]"].get_ydata(), jumps)
    np.testing.assert_array_equal(lines["_true controller.theta_hat[2]"].get_ydata(), r["controller.theta_star[2]"])
    for ax in fig.axes:
        marks = [ln for ln in ax.get_lines() if ln.get_linestyle() == "-."]
        assert sorted(float(ln.get_xdata()[0]) for ln in marks) == [0.5, 1.5]
    # a scalar truth is held over the run; no truth, no dotted line
    fig = figure(r, truths={"controller.theta_hat[1]": 4.0})
    estimates = next(ax for ax in fig.axes if ax.get_title(loc="left") == "parameter estimates")
    dotted = [ln for ln in estimates.get_lines() if ln.get_linestyle() == ":" and len(ln.get_xdata())]
    assert len(dotted) == 2 and set(dotted[0].get_ydata()) == {4.0}
    legend = [text.get_text() for text in estimates.get_legend().get_texts()]
    assert legend.count("true value (dotted, estimate's colour)") == 1 and not any("_true" in x for x in legend)
    bare = synthetic(["controller.theta_hat[1]"])
    assert all(ln.get_linestyle() == "-" for ln in figure(bare).axes[0].get_lines())
