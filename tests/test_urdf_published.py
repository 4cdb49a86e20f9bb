"""Published URDFs, as the example-robot-data package distributes them (not edited here), imported by modelgen and
compared with Pinocchio's own URDF parser and algorithms at random states: D (crba), φ (generalized gravity),
C q̇ and the Christoffel C v (nonLinearEffects, by polarisation), Y θ with v ≠ q̇, inverse (rnea) and forward (aba)
dynamics.  The joints modelgen locks (``--lock``, everything off the ``--tip`` path, mimic joints with their
leader) are locked in Pinocchio too (``buildReducedModel``) at the same values."""

from __future__ import annotations

import importlib.metadata
import json
import math
from pathlib import Path

import numpy as np
import pytest

import modelgen
from modelgen.errors import RobotSpecError

pin = pytest.importorskip("pinocchio")


def _robots_dir() -> Path:
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed (pip install .[test])")
    return Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))


#: (URDF, lock, tip, dof): real robots, serial arms, trees reduced by --tip, mimic fingers locked with their leader
CASES = {
    "ur3": ("ur_description/urdf/ur3_robot.urdf", {}, None, 6),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", {}, None, 6),
    "ur10": ("ur_description/urdf/ur10_robot.urdf", {}, None, 6),
    "double_pendulum": ("double_pendulum_description/urdf/double_pendulum.urdf", {}, None, 2),
    "double_pendulum_continuous": ("double_pendulum_description/urdf/double_pendulum_continuous.urdf", {}, None, 2),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", {}, None, 7),
    "panda_hand": ("panda_description/urdf/panda.urdf", {}, "panda_link8", 7),
    "panda_hand_open": ("panda_description/urdf/panda.urdf", {"panda_finger_joint1": 0.03}, "panda_link8", 7),
    "kinova": ("kinova_description/robots/kinova.urdf", {}, None, 6),
    "talos_left_arm": ("talos_data/robots/talos_left_arm.urdf", {"gripper_left_joint": -0.4}, None, 6),
    "z1": ("z1_description/urdf/z1.urdf", {}, None, 7),
}


def _q(model, values: dict[str, float]) -> np.ndarray:
    """A configuration of ``model`` with joint ``name`` at ``values[name]`` (0 otherwise; continuous joints
    take (cos, sin))."""
    q = pin.neutral(model)
    for jid in range(1, model.njoints):
        name, joint = model.names[jid], model.joints[jid]
        value = values.get(name, 0.0)
        if joint.nq == 2:
            q[joint.idx_q : joint.idx_q + 2] = (math.cos(value), math.sin(value))
        else:
            q[joint.idx_q] = value
    return q


def _pinocchio(path: Path, robot, lock: dict[str, float], tip: str | None):
    """Pinocchio's model of the URDF with every joint locked that modelgen locked, at the same value."""
    full = pin.buildModelFromUrdf(str(path))
    original = {safe: k.split(":", 1)[1] for k, safe in robot.renamed if k.startswith("joint:")}
    kept = [original.get(j.name, j.name) for j in robot.joints]
    values = dict(lock)
    mimics = _mimics(path)
    for name, (leader, m, b) in mimics.items():  # locked with its leader
        if name not in values and leader not in kept:
            values[name] = m * values.get(leader, 0.0) + b
    ids = [jid for jid in range(1, full.njoints) if full.names[jid] not in kept]
    reduced = pin.buildReducedModel(full, ids, _q(full, values)) if ids else full
    assert list(reduced.names)[1:] == kept  # same joints, same (depth-first) order
    return reduced, reduced.createData()


def _mimics(path: Path) -> dict[str, tuple[str, float, float]]:
    import xml.etree.ElementTree as ET

    out = {}
    for joint in ET.parse(path).getroot().findall("joint"):
        mimic = joint.find("mimic")
        if mimic is not None and joint.get("type") != "fixed":
            out[joint.get("name")] = (
                mimic.get("joint"),
                float(mimic.get("multiplier", 1)),
                float(mimic.get("offset", 0)),
            )
    return out


def _rel(actual, expected, rel: float, what: str) -> None:
    scale = max(float(np.abs(expected).max()), 1e-12)
    err = float(np.abs(np.asarray(actual) - np.asarray(expected)).max())
    assert err <= rel * scale, f"{what}: {err:.3e} > {rel:.0e} x {scale:.3e}"


@pytest.mark.parametrize("case", sorted(CASES))
def test_published_urdf_matches_pinocchio(case: str) -> None:
    rel_path, lock, tip, dof = CASES[case]
    path = _robots_dir() / rel_path
    robot = modelgen.load_robot(path, lock=lock, tip=tip)
    assert robot.dof == dof
    num = modelgen.numeric(modelgen.derive(robot))
    model, data = _pinocchio(path, robot, lock, tip)
    rng = np.random.default_rng(7)
    theta = np.asarray(num.theta, dtype=float)
    for _ in range(4):
        angles = rng.uniform(-np.pi, np.pi, dof)
        q = _q(model, dict(zip(model.names[1:], angles)))
        qd, qdd, v, vd, u = (rng.normal(0.0, 1.0, dof) for _ in range(5))
        D = pin.crba(model, data, q)
        D = np.triu(D) + np.triu(D, 1).T
        g = pin.computeGeneralizedGravity(model, data, q)

        c = {name: pin.nonLinearEffects(model, data, q, x) - g for name, x in (("s", qd + v), ("qd", qd), ("v", v))}
        Cv = 0.5 * (c["s"] - c["qd"] - c["v"])  # the Christoffel C(q, q̇) v: bilinear and symmetric
        _rel(num.D(angles), D, 1e-9, f"{case}: D")
        _rel(num.phi(angles), g, 1e-9, f"{case}: phi")
        _rel(num.C(angles, qd) @ qd, c["qd"], 1e-9, f"{case}: C qd")
        _rel(num.C(angles, qd) @ v, Cv, 1e-9, f"{case}: C v")
        _rel(num.Y(angles, qd, v, vd) @ theta, D @ vd + Cv + g, 1e-9, f"{case}: Y theta")
        _rel(num.inverse_dynamics(angles, qd, qdd), pin.rnea(model, data, q, qd, qdd), 1e-9, f"{case}: rnea")
        _rel(num.forward_dynamics(angles, qd, u), pin.aba(model, data, q, qd, u), 1e-9, f"{case}: aba")


def test_names_are_mapped_and_recorded() -> None:
    """The double pendulum's robot name `2dof_planar` is not a C identifier: mapped, and said in `renamed`."""
    robot = modelgen.load_robot(_robots_dir() / "double_pendulum_description/urdf/double_pendulum.urdf")
    assert robot.name == "robot_2dof_planar"
    assert dict(robot.renamed) == {"robot:2dof_planar": "robot_2dof_planar"}


def test_a_tree_without_a_tip_names_the_branch_and_the_options() -> None:
    with pytest.raises(RobotSpecError, match=r"link\[panda_hand\]: expected one moving branch .*--tip LINK"):
        modelgen.load_robot(_robots_dir() / "panda_description/urdf/panda.urdf")


def test_a_mimic_joint_follows_its_locked_leader() -> None:
    """To the right finger: panda_finger_joint2 is on the path, but it mimics joint 1, which is off it (locked at
    0), so it is locked with it: the arm's 7 joints remain."""
    robot = modelgen.load_robot(_robots_dir() / "panda_description/urdf/panda.urdf", tip="panda_rightfinger")
    assert [j.name for j in robot.joints] == [f"panda_joint{k}" for k in range(1, 8)]


def test_bad_lock_and_tip_are_one_line_errors() -> None:
    path = _robots_dir() / "ur_description/urdf/ur5_robot.urdf"
    with pytest.raises(RobotSpecError, match=r"--lock wrist_9_joint: expected the name of a moving joint"):
        modelgen.load_robot(path, lock={"wrist_9_joint": 0.0})
    with pytest.raises(RobotSpecError, match=r"--tip: expected the name of a link of the URDF, got 'hand'"):
        modelgen.load_robot(path, tip="hand")


def test_cli_lock_tip_and_the_manifest(tmp_path, capsys) -> None:
    from modelgen.cli import main

    ur5 = str(_robots_dir() / "ur_description/urdf/ur5_robot.urdf")
    assert main(["derive", ur5, "--lock", "wrist_3_joint=0.5", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["dof"] == 5 and "wrist_3_joint" not in str(summary["joints"])
    for bad, field in (("wrist_3_joint", "--lock"), ("wrist_3_joint=nan", "--lock"), ("nope=1", "--lock nope")):
        assert main(["check", ur5, "--lock", bad]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and f"ur5_robot.urdf: {field}" in err, err
    planar2 = str(Path(__file__).resolve().parents[1] / "examples" / "robots" / "planar2.yaml")
    assert main(["derive", planar2, "--tip", "forearm"]) == 2
    assert "--tip: expected a URDF robot" in capsys.readouterr().err
    pendulum = str(_robots_dir() / "double_pendulum_description/urdf/double_pendulum.urdf")
    out = tmp_path / "pendulum"
    assert main(["generate", pendulum, "--out", str(out), "--fmi", "2", "--quiet", "--lock", "joint2=0.3"]) == 0
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["robot"] == "robot_2dof_planar"
    assert manifest["renamed"] == {"robot:2dof_planar": "robot_2dof_planar"}
    assert manifest["load"] == {"gravity": None, "lock": {"joint2": 0.3}, "tip": None}


def test_export_takes_lock_and_tip(tmp_path) -> None:
    """`modelgen export pd` of the double pendulum with joint2 frozen: a one-joint controller (q[0] only)."""
    from modelgen.cli import main

    pendulum = str(_robots_dir() / "double_pendulum_description/urdf/double_pendulum.urdf")
    out = tmp_path / "pd"
    assert main(["export", "pd", "--robot", pendulum, "--lock", "joint2=0.3", "--out", str(out), "--quiet"]) == 0
    readme = (out / "README.md").read_text()
    assert "`q[0]`" in readme and "`q[1]`" not in readme
    assert json.loads((out / "manifest.json").read_text())["export"]["library"] == "robot_2dof_planar_pd"
