"""`--out` of generate, generate-teleop and export: a folder modelgen did not write is never replaced.

The commands build in a temporary sibling and rename it over ``--out`` at the end; what is there is
replaced only when it is empty or an earlier output (modelgen's manifest.json).  A project folder
given by mistake is refused (exit 2, one line) before anything is built, and left as it was.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys

import pytest
from conftest import EXAMPLES

ROBOT = str(EXAMPLES / "planar2.yaml")
COMMANDS = {
    "generate": ["modelgen", "generate", ROBOT, "--fmi", "2"],
    "generate-teleop": ["modelgen", "generate-teleop", "--fmi", "2"],
    "export": ["modelgen", "export", "trajectory_cubic", "--robot", ROBOT],
}


def _run(command: str, out) -> subprocess.CompletedProcess:
    module, *args = COMMANDS[command]
    return subprocess.run([sys.executable, "-m", module, *args, "--out", str(out)], capture_output=True, text=True)


def _tree(folder) -> dict:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("command", COMMANDS)
def test_a_folder_with_other_files_is_refused_and_left_as_it_was(command, tmp_path):
    project = tmp_path / "project"
    (project / "src").mkdir(parents=True)
    (project / "src" / "main.c").write_text("int main(void) { return 0; }\n")
    (project / "manifest.json").write_text(json.dumps({"generator": "someone else"}))  # not modelgen's
    before = _tree(project)
    proc = _run(command, project)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1
    assert "--out: expected a new or empty folder, or one modelgen wrote" in proc.stderr
    assert _tree(project) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["project"]  # no staging folder left behind


@pytest.mark.parametrize("command", COMMANDS)
def test_a_file_is_refused(command, tmp_path):
    target = tmp_path / "notes.txt"
    target.write_text("keep me")
    proc = _run(command, target)
    assert proc.returncode == 2 and "--out: expected a folder to write, got a file" in proc.stderr, proc.stderr
    assert target.read_text() == "keep me"


def test_an_earlier_output_is_replaced_and_an_empty_folder_is_used(tmp_path):
    out = tmp_path / "export"
    out.mkdir()  # empty: fine
    assert _run("export", out).returncode == 0
    (out / "stale.txt").write_text("from an earlier run")
    first = json.loads((out / "manifest.json").read_text())
    assert first["export"] == {
        "controller": "trajectory_cubic",
        "library": "planar2_trajectory_cubic",
        "target": "host",
        "precision": "double",
    }
    proc = _run("export", out)  # an earlier export: replaced as a whole
    assert proc.returncode == 0, proc.stderr
    assert not (out / "stale.txt").exists()
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest == first  # deterministic
    for rel, digest in manifest["outputs"].items():
        assert hashlib.sha256((out / rel).read_bytes()).hexdigest() == digest, rel
    assert set(manifest["outputs"]) | {"manifest.json"} == set(_tree(out))
