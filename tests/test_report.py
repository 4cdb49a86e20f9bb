"""``cosim report`` on scenarios built in a temporary folder: runs, skips, failures, and the numbers of
the Markdown report against metrics recomputed here from the written CSV."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from cosim.cli import main
from cosim.system import SystemError_, parse_system
from cosim.verify.scenario_report import leading_comment, write_report
from modelgen.fmu.build import build_fmu
from modelgen.fmu.teleop import environment_component, human_operator_component, slave_component
from modelgen.fmu.teleop_controllers import master_force_design_component, teleop_controller_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

T, H = 1.0, 1e-3  # stop time and macro step of the test scenario: windows of 0.1 s = 100 steps
CONNECTIONS = [
    ["operator.F_h_star", "master.F_h_star"],
    ["environment.F_e", "master.F_e"],
    ["master.x_m", "operator.x_m"],
    ["master.v_m", "operator.v_m"],
    ["master.a_m", "operator.a_m"],
    ["master.x_m", "controller.x_m"],
    ["master.v_m", "controller.v_m"],
    ["master.a_m", "controller.a_m"],
    ["slave.x_s", "controller.x_s"],
    ["slave.v_s", "controller.v_s"],
    ["controller.tau_s", "slave.tau_s"],
    ["slave.x_s", "environment.x_s"],
    ["slave.v_s", "environment.v_s"],
    ["slave.a_s", "environment.a_s"],
    ["environment.F_e", "slave.F_e"],
]


@pytest.fixture(scope="module")
def scenarios(tmp_path_factory) -> Path:
    """A scenario folder: one runnable teleoperator, one with a missing FMU, one invalid file."""
    root = tmp_path_factory.mktemp("report")
    fmus = root / "fmus"
    comps = {
        "operator": human_operator_component("sine"),
        "master": master_force_design_component(),
        "controller": teleop_controller_component("adaptive"),
        "slave": slave_component(),
        "environment": environment_component("constant"),
    }
    for name, comp in comps.items():
        build_fmu(comp, 2, fmus / f"{name}.fmu")
    systems = root / "systems"
    systems.mkdir()
    components = {name: {"fmu": f"../fmus/{name}.fmu"} for name in comps}
    components["operator"]["parameters"] = {"amplitude": 5.0, "frequency": 2.0}
    components["environment"]["parameters"] = {"M0": 0.05}
    good = {
        "name": "tiny_teleop",
        "description": "Adaptive slave under a sine force: F_h = F_e and v_s - v_m falls.",
        "step": H,
        "stop_time": T,
        "components": components,
        "connections": CONNECTIONS,
        "record": ["operator.F_h", "controller.e", "controller.V", "controller.theta_hat[1]"],
    }
    (systems / "a_tiny.yaml").write_text("# Replaced by the description.\n" + yaml.safe_dump(good, sort_keys=False))
    missing = {**good, "name": "no_fmus", "description": None}
    missing["components"] = {**components, "slave": {"fmu": "../fmus/not_built_yet.fmu"}}
    (systems / "b_missing.yaml").write_text(
        "# Needs an FMU that nobody built.\n# Second line of the claim.\n\n" + yaml.safe_dump(missing, sort_keys=False)
    )
    bad = {**good, "name": "bad_step", "step": -1.0}
    del bad["description"]
    (systems / "c_bad.yaml").write_text("# A broken scenario.\n" + yaml.safe_dump(bad, sort_keys=False))
    return systems


@pytest.fixture(scope="module")
def report(scenarios, tmp_path_factory):
    """The report of the scenario folder, written through the CLI (status 1: one scenario is invalid)."""
    out = tmp_path_factory.mktemp("report_out") / "cosim"
    status = main(["report", "--systems", str(scenarios), "--out", str(out)])
    return status, out


def _csv(path: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Read a result CSV with plain string handling (not the package's reader)."""
    lines = path.read_text().splitlines()
    header = [cell.split(" [")[0] for cell in lines[0].split(",")]
    data = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    return data[:, 0], {name: data[:, k] for k, name in enumerate(header) if k}


def _row(md: str, label: str) -> list[float]:
    """The numbers of the Markdown table row whose first cell contains ``label``."""
    for line in md.splitlines():
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]  # \| is escaped
        if line.startswith("|") and label in cells[0]:
            return [float(m) for c in cells[1:] for m in re.findall(r"[-+]?\d\.\d{3}e[-+]\d+", c)]
    raise AssertionError(f"no row {label!r} in the report")


def _close(printed: float, exact: float) -> bool:
    return abs(printed - exact) <= 6e-4 * abs(exact) + 1e-300  # four significant digits


def test_status_and_files(report):
    status, out = report
    assert status == 1  # c_bad.yaml fails; the others run or are skipped
    md = (out / "report.md").read_text()
    for ext in ("csv", "npz", "png"):
        assert (out / "a_tiny" / f"tiny_teleop.{ext}").is_file()
    assert (out / "a_tiny" / "tiny_teleop.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (out / "b_missing").exists() and not (out / "c_bad").exists()
    assert sorted(p.name for p in out.iterdir()) == ["a_tiny", "report.md"]  # no temporary files left
    # every relative link of the report leads to an existing file
    links = re.findall(r"\]\(([^)#]+)\)", md)
    assert len(links) >= 5
    for link in links:
        assert (out / link).is_file(), link


def test_sections_descriptions_and_notes(report):
    _, out = report
    md = (out / "report.md").read_text()
    sections = re.findall(r"^## (\w+)", md, flags=re.M)
    assert sections == ["a_tiny", "b_missing", "c_bad"]
    a, b, c = re.split(r"^## \w+", md, flags=re.M)[1:]
    assert "**ok**" in a and "> Adaptive slave under a sine force: F_h = F_e and v_s - v_m falls." in a
    assert "Replaced by the description" not in a
    assert "**skipped**" in b and "`../fmus/not_built_yet.fmu`" in b
    assert "> Needs an FMU that nobody built.\n> Second line of the claim." in b
    assert "**failed**" in c and "step: expected a positive number, got -1.0" in c and "> A broken scenario." in c
    assert "| [b_missing](#b_missing) | skipped |" in md


def test_run_summary(report):
    _, out = report
    md = (out / "report.md").read_text()
    assert f"| stop time | {T:g} s |" in md
    assert f"| macro step | {H:g} s ({round(T / H)} steps, gauss-seidel) |" in md
    assert "| FMUs | 5: operator (`operator.fmu`), master (`master.fmu`)" in md
    wall = float(re.search(r"\| wall time \(master loop\) \| ([\d.]+) s \|", md).group(1))
    rtf = float(re.search(r"\| real-time factor \| ([\d.]+) \|", md).group(1))
    # real-time factor = T / wall, both printed rounded (wall to 1 ms, the factor to 0.1)
    assert rtf > 0 and T / (rtf + 0.05) <= wall + 5e-4 and T / (rtf - 0.05) >= wall - 5e-4, (wall, rtf)


def test_metrics_match_the_csv(report):
    """max |F_h − F_e|, first/last 10 % of |v_s − v_m|, Eq. (67) per 0.1 s window, e and V, from the CSV."""
    _, out = report
    md = (out / "report.md").read_text()
    t, col = _csv(out / "a_tiny" / "tiny_teleop.csv")
    assert t.size == round(T / H) + 1
    dv = col["slave.v_s"] - col["master.v_m"]
    n = round(0.1 * T / H)  # samples per 10 % window
    exact = {
        "max \\|F_h − F_e\\|": np.abs(col["operator.F_h"] - col["environment.F_e"]).max(),
        "first 10 %": np.abs(dv[:n]).max(),  # t < 0.1 T
        "last 10 %": np.abs(dv[-n:]).max(),  # t > 0.9 T
    }
    for label, value in exact.items():
        (printed,) = _row(md, label)
        assert _close(printed, value), (label, printed, value)
    # windowed mean square: trapezoid over samples k n .. (k + 1) n, divided by the window length
    ms = [
        np.sum(0.5 * (dv[k * n : (k + 1) * n] ** 2 + dv[k * n + 1 : (k + 1) * n + 1] ** 2) * H) / (n * H)
        for k in range(10)
    ]
    printed = _row(md, "mean square")
    assert len(printed) == 10 and all(_close(p, e) for p, e in zip(printed, ms)), (printed, ms)
    assert "| window start [s] | 0 | 0.1 | 0.2 |" in md
    # tracking: largest |e| over the last 10 % and |e(T)|
    e = col["controller.e"]
    max_last, final = _row(md, "`controller.e`")
    assert _close(max_last, np.abs(e[-n:]).max()) and _close(final, abs(e[-1]))
    V = col["controller.V"]
    v0, v1 = (float(x) for x in re.search(r"V\(0\) = (\S+), V\(T\) = (\S+)\.", md).groups())
    assert _close(v0, V[0]) and _close(v1, V[-1])
    theta = float(re.search(r"`controller.theta_hat\[1\]` = (\S+?)\.?$", md, flags=re.M).group(1))
    assert _close(theta, col["controller.theta_hat[1]"][-1])
    # and the claim of the scenario shows in the numbers: the force design makes F_h = F_e
    assert exact["max \\|F_h − F_e\\|"] < 1e-10


def test_only_selects_and_rejects(scenarios, tmp_path, capsys):
    out = tmp_path / "only"
    path, outcomes = write_report(scenarios, out, only=["tiny_teleop"])  # by system name
    assert [o.stem for o in outcomes] == ["a_tiny"] and outcomes[0].status == "ok"
    assert re.findall(r"^## (\w+)", path.read_text(), flags=re.M) == ["a_tiny"]
    assert main(["report", "--systems", str(scenarios), "--out", str(out), "--only", "b_missing", "--no-plot"]) == 1
    capsys.readouterr()
    assert main(["report", "--systems", str(scenarios), "--out", str(out), "--only", "nothing_like_it"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--only nothing_like_it: expected one of the scenarios (a_tiny, b_missing" in err
    assert main(["report", "--systems", str(tmp_path / "none"), "--out", str(out)]) == 2
    assert capsys.readouterr().err.startswith(f"cosim: error: {tmp_path / 'none'}: <folder>: expected")


def test_leading_comment_stops_at_the_first_other_line(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("#   indented text\n#\n# after an empty comment line\nname: x\n# not part of it\n")
    assert leading_comment(p) == "  indented text\n\nafter an empty comment line"


def test_description_must_be_text(scenarios):
    doc = yaml.safe_load((scenarios / "a_tiny.yaml").read_text())
    assert parse_system(doc, "a.yaml", scenarios).description == doc["description"]
    doc["description"] = ["a", "list"]
    with pytest.raises(SystemError_, match=r"^a.yaml: description: expected a text, got \['a', 'list'\]$"):
        parse_system(doc, "a.yaml", scenarios)
