"""Results are identical run to run: the same system and seeds give bit-identical results, in one process and
across processes (the ``cosim run`` CLI); another seed of the channel's jitter/loss stream gives another run."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT, build_scenario_a_fmus

import cosim
from modelgen.fmu.channel import channel_component

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")


@pytest.fixture(scope="module")
def jittery_system(tmp_path_factory) -> Path:
    """Scenario (a) with a lossy, jittery channel (seeded) between the master and the slave controller."""
    tmp = tmp_path_factory.mktemp("determinism")
    build_scenario_a_fmus(tmp, {"channel_delay": channel_component()})
    doc = yaml.safe_load((ROOT / "examples" / "systems" / "teleop_a_adaptive.yaml").read_text())
    for spec in doc["components"].values():
        spec["fmu"] = str(tmp / Path(spec["fmu"]).name)
    doc["components"]["channel"] = {
        "fmu": str(tmp / "channel_delay.fmu"),
        "parameters": {"delay": 0.005, "jitter": 0.004, "loss": 0.2, "seed": 7},
    }
    conns = [c for c in doc["connections"] if c[1] not in ("controller.x_m", "controller.v_m")]
    conns += [
        ["master.x_m", "channel.fwd_in[1]"],
        ["master.v_m", "channel.fwd_in[2]"],
        ["channel.fwd_out[1]", "controller.x_m"],
        ["channel.fwd_out[2]", "controller.v_m"],
    ]
    doc["connections"] = conns
    doc["stop_time"] = 2.0
    doc["name"] = "jittery"
    path = tmp / "jittery.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def _arrays(result) -> dict[str, np.ndarray]:
    return {name: np.asarray(result[name]) for name in result.names}


def test_same_seed_same_bits_in_process(jittery_system):
    system = cosim.load_system(jittery_system)
    a, b = _arrays(cosim.run(system)), _arrays(cosim.run(system))
    assert a.keys() == b.keys() and "channel.fwd_out[1]" in a
    for name in a:
        assert np.array_equal(a[name], b[name]), name  # bitwise, not approximately
    # the channel really drops and delays samples: its output is not the master's signal shifted by a constant
    lag = round(0.005 / system.step)
    assert not np.array_equal(a["channel.fwd_out[1]"][lag:], a["master.x_m"][:-lag])


def test_other_seed_other_run(jittery_system):
    doc = yaml.safe_load(jittery_system.read_text())
    doc["components"]["channel"]["parameters"]["seed"] = 8
    other = jittery_system.with_name("jittery_seed8.yaml")
    other.write_text(yaml.safe_dump(doc))
    a = cosim.run(cosim.load_system(jittery_system))
    b = cosim.run(cosim.load_system(other))
    assert not np.array_equal(np.asarray(a["channel.fwd_out[1]"]), np.asarray(b["channel.fwd_out[1]"]))


def test_same_bits_across_processes(jittery_system, tmp_path):
    outs = []
    for k in range(2):
        out = tmp_path / f"run{k}"
        cmd = [sys.executable, "-m", "cosim", "run", str(jittery_system), "--out", str(out), "--quiet"]
        subprocess.run(cmd, check=True, capture_output=True, text=True)
        outs.append(out)
    assert (outs[0] / "jittery.csv").read_bytes() == (outs[1] / "jittery.csv").read_bytes()
    a, b = np.load(outs[0] / "jittery.npz"), np.load(outs[1] / "jittery.npz")
    assert sorted(a.files) == sorted(b.files)
    for name in a.files:
        assert np.array_equal(a[name], b[name]), name


def test_generated_files_depend_on_the_robot_files_content_not_its_path(tmp_path):
    """The same robot file read by a relative path from one folder and by an absolute path from another copy gives
    byte-identical FMUs (GUIDs included), C files and manifest, and no file names the folders it came from."""
    from conftest import EXAMPLES

    first, second = tmp_path / "a", tmp_path / "elsewhere" / "deeper"
    second.mkdir(parents=True)
    shutil.copy(EXAMPLES / "rotor1.yaml", second / "rotor1.yaml")
    cli = [sys.executable, "-m", "modelgen", "generate"]
    subprocess.run(
        [*cli, "rotor1.yaml", "--out", str(first), "--fmi", "both", "--quiet"], cwd=EXAMPLES, check=True, timeout=600
    )
    subprocess.run(
        [*cli, str(second / "rotor1.yaml"), "--out", str(tmp_path / "b"), "--fmi", "both", "--quiet"],
        cwd=tmp_path,
        check=True,
        timeout=600,
    )
    files = sorted(p.relative_to(first) for p in first.rglob("*") if p.is_file())
    assert len(files) > 10 and files == sorted(
        p.relative_to(tmp_path / "b") for p in (tmp_path / "b").rglob("*") if p.is_file()
    )
    for rel in files:
        a, b = (first / rel).read_bytes(), (tmp_path / "b" / rel).read_bytes()
        assert a == b, rel
        if rel.suffix == ".fmu":
            with zipfile.ZipFile(first / rel) as zf:
                text = b"".join(zf.read(n) for n in zf.namelist() if not n.startswith("binaries/"))
        else:
            text = a
        for folder in (str(EXAMPLES), str(tmp_path), str(second)):
            assert folder.encode() not in text, (rel, folder)
