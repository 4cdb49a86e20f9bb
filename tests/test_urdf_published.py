"""Published URDFs, as the example-robot-data package distributes them (not edited here), imported by modelgen and
compared with Pinocchio's own URDF parser and algorithms at random states: D (crba), φ (generalized gravity),
C q̇ and the Christoffel C v (nonLinearEffects, by polarisation), Y θ with v ≠ q̇, inverse (rnea) and forward (aba)
dynamics.  The joints modelgen locks (``--lock``, everything off the ``--tip`` path, mimic joints with their
leader) are locked in Pinocchio too (``buildReducedModel``) at the same values.  Kinematic trees (hands, legged
robots, two arms on a torso) and mimic joints reduced to the independent coordinates are compared with
Pinocchio's own mimic joints (``buildModelFromUrdf(..., mimic=True)``); Pinocchio orders sibling joints by name,
modelgen in file order, so the comparison permutes the coordinates by name."""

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
    take (cos, sin); mimic joints follow their leader)."""
    q = pin.neutral(model)
    for jid in range(1, model.njoints):
        name, joint = model.names[jid], model.joints[jid]
        value = values.get(name, 0.0)
        if joint.nq == 0:  # a mimic joint: no coordinate of its own
            continue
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


#: (URDF, coordinates, joints with the mimic ones): trees and mimic joints, whole robots
TREES = {
    "panda_with_fingers": ("panda_description/urdf/panda.urdf", 8, 9),
    "allegro_hand": ("allegro_hand_description/urdf/allegro_right_hand.urdf", 16, 16),
    "solo12": ("solo_description/robots/solo12.urdf", 12, 12),
    "baxter": ("baxter_description/urdf/baxter.urdf", 17, 19),
}
SLOW_TREES = {
    "pr2": ("pr2_description/urdf/pr2.urdf", 20, 30),
    "talos_reduced": ("talos_data/robots/talos_reduced.urdf", 32, 32),
}


def _compare_tree(rel_path: str, dof: int, joints: int) -> None:
    path = _robots_dir() / rel_path
    robot = modelgen.load_robot(path)
    assert (robot.dof, len(robot.joints), robot.is_tree) == (dof, joints, True)
    num = modelgen.numeric(modelgen.derive(robot))
    model = pin.buildModelFromUrdf(str(path), mimic=True)
    data = model.createData()
    original = {safe: k.split(":", 1)[1] for k, safe in robot.renamed if k.startswith("joint:")}
    names = [original.get(j.name, j.name) for j in robot.coordinates]
    P = np.zeros((dof, dof))  # ours = P · Pinocchio's
    for a, name in enumerate(names):
        P[a, model.joints[model.getJointId(name)].idx_v] = 1.0
    assert model.nv == dof and np.allclose(P.sum(axis=0), 1.0)
    rng = np.random.default_rng(11)
    theta = np.asarray(num.theta, dtype=float)
    for _ in range(3):
        angles = rng.uniform(-np.pi, np.pi, dof)
        q = _q(model, dict(zip(names, angles)))
        qd, qdd, v, vd, u = (rng.normal(0.0, 1.0, dof) for _ in range(5))
        D = pin.crba(model, data, q)
        D = P @ (np.triu(D) + np.triu(D, 1).T) @ P.T
        g = P @ pin.computeGeneralizedGravity(model, data, q)
        c = {k: P @ pin.nonLinearEffects(model, data, q, P.T @ x) - g for k, x in (("s", qd + v), ("qd", qd), ("v", v))}
        Cv = 0.5 * (c["s"] - c["qd"] - c["v"])
        _rel(num.D(angles), D, 1e-9, f"{rel_path}: D")
        _rel(num.phi(angles), g, 1e-9, f"{rel_path}: phi")
        _rel(num.C(angles, qd) @ qd, c["qd"], 1e-9, f"{rel_path}: C qd")
        _rel(num.C(angles, qd) @ v, Cv, 1e-9, f"{rel_path}: C v")
        _rel(num.Y(angles, qd, v, vd) @ theta, D @ vd + Cv + g, 1e-9, f"{rel_path}: Y theta")
        _rel(num.inverse_dynamics(angles, qd, qdd), D @ qdd + c["qd"] + g, 1e-9, f"{rel_path}: inverse dynamics")
        # Pinocchio's ABA does not take mimic joints: D q̈ = u − h solved from its CRBA and RNEA
        _rel(num.forward_dynamics(angles, qd, u), np.linalg.solve(D, u - c["qd"] - g), 1e-9, f"{rel_path}: fd")


@pytest.mark.parametrize("case", sorted(TREES))
def test_published_tree_and_mimic_joints_match_pinocchio(case: str) -> None:
    _compare_tree(*TREES[case])


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(SLOW_TREES))
def test_large_published_trees_match_pinocchio(case: str) -> None:
    _compare_tree(*SLOW_TREES[case])


def test_a_tree_keeps_its_branches_and_depth_first_order() -> None:
    """Panda with its hand: 7 arm joints, finger 1 on link 7's hand, finger 2 its mimic (q = q_finger1)."""
    robot = modelgen.load_robot(_robots_dir() / "panda_description/urdf/panda.urdf")
    assert [j.name for j in robot.joints] == [f"panda_joint{k}" for k in range(1, 8)] + [
        "panda_finger_joint1",
        "panda_finger_joint2",
    ]
    assert robot.parents == (-1, 0, 1, 2, 3, 4, 5, 6, 6)
    mimic = robot.joints[8].mimic
    assert mimic is not None and (mimic.leader, mimic.multiplier, mimic.offset) == (7, 1, 0)
    assert robot.dof == 8 and [j.name for j in robot.coordinates][-1] == "panda_finger_joint1"
    solo = modelgen.load_robot(_robots_dir() / "solo_description/robots/solo12.urdf")
    assert [j.name for j in solo.joints][:4] == ["FL_HAA", "FL_HFE", "FL_KFE", "FR_HAA"]  # a leg, then the next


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


def test_plant_fmu_of_a_tree_with_a_mimic_joint(tmp_path) -> None:
    """Panda with its fingers (8 coordinates, finger 2 a mimic): the plant FMU's q̈ at rest under gravity is
    Pinocchio's D⁻¹(−g) at the same q, and the FMU passes fmpy's validation."""
    import fmpy
    from fmpy.validation import validate_fmu

    from modelgen.fmu.build import build_fmu
    from modelgen.fmu.plant import plant_component
    from modelgen.fmu.robot_models import RobotModels

    path = _robots_dir() / "panda_description/urdf/panda.urdf"
    robot = modelgen.load_robot(path)
    fmu = build_fmu(plant_component(RobotModels.derive(robot)), 2, tmp_path / "panda_plant.fmu")
    assert validate_fmu(str(fmu)) == []
    q0 = [0.1, -0.3, 0.2, -1.5, 0.3, 1.2, 0.4, 0.02]
    start = {f"q0[{i + 1}]": v for i, v in enumerate(q0)}
    out = [f"qdd[{i + 1}]" for i in range(8)]
    result = fmpy.simulate_fmu(str(fmu), stop_time=0.002, step_size=0.001, start_values=start, output=out)
    qdd = np.array([result[name][0] for name in out])
    model = pin.buildModelFromUrdf(str(path), mimic=True)
    data = model.createData()
    q = _q(model, dict(zip([j.name for j in robot.coordinates], q0)))
    D = pin.crba(model, data, q)
    D = np.triu(D) + np.triu(D, 1).T
    _rel(qdd, np.linalg.solve(D, -pin.computeGeneralizedGravity(model, data, q)), 1e-10, "panda plant FMU: qdd(0)")


def test_cosimulation_of_a_tree_under_slotine_li(tmp_path) -> None:
    """Panda with its fingers (a tree with a mimic joint, 8 coordinates) tracking sines under the Slotine–Li law,
    plant, controller and trajectory as FMUs in the co-simulation master: the proof's identity V(T) − V(0) =
    −∫ sᵀ K_D s dt (Eq. 15), its O(h) sampling gap extrapolated from h and h/2 (cosim.verify.scenarios)."""
    import yaml

    from cosim import load_system, run
    from cosim.verify import scenarios
    from modelgen.fmu.build import build_fmu
    from modelgen.fmu.controllers import controller_component
    from modelgen.fmu.plant import plant_component
    from modelgen.fmu.robot_models import RobotModels
    from modelgen.fmu.trajectory import trajectory_component

    robot = modelgen.load_robot(_robots_dir() / "panda_description/urdf/panda.urdf")
    models = RobotModels.derive(robot)
    n = robot.dof
    parts = {
        "plant": plant_component(models),
        "controller": controller_component(models, "slotine_li"),
        "trajectory": trajectory_component("sine", n, name="panda_trajectory"),
    }
    fmus = {key: build_fmu(c, 2, tmp_path / f"{key}.fmu") for key, c in parts.items()}
    amplitude = {f"amplitude[{k + 1}]": 0.3 if k < 7 else 0.01 for k in range(n)}
    offset = {f"offset[{k + 1}]": (-1.5 if k == 3 else 0.0) if k < 7 else 0.02 for k in range(n)}
    connections = []
    for k in range(1, n + 1):
        connections += [[f"trajectory.{x}_d[{k}]", f"controller.{x}_d[{k}]"] for x in ("q", "qd", "qdd")]
        connections += [[f"plant.{x}[{k}]", f"controller.{x}[{k}]"] for x in ("q", "qd")]
        connections.append([f"controller.tau[{k}]", f"plant.tau[{k}]"])
    system = {
        "name": "panda_slotine_li",
        "step": 0.001,
        "stop_time": 0.5,
        "algorithm": "gauss-seidel",
        "components": {
            "trajectory": {"fmu": str(fmus["trajectory"]), "parameters": {**amplitude, **offset}},
            # wrist and fingers carry little inertia: gains the 1 ms sampled loop keeps stable (h K_D / D_kk < 2)
            "controller": {
                "fmu": str(fmus["controller"]),
                "parameters": {"KD[5]": 1.0, "KD[6]": 1.0, "KD[7]": 0.2, "KD[8]": 0.5},
            },
            "plant": {"fmu": str(fmus["plant"]), "parameters": {"q0[4]": -1.4, "q0[8]": 0.02}},
        },
        "connections": connections,
        "record": ["controller.V"] + [f"controller.s[{k}]" for k in range(1, n + 1)],
    }
    path = tmp_path / "panda.yaml"
    path.write_text(yaml.safe_dump(system))
    loaded = load_system(path)
    result = run(loaded)
    V = result["controller.V"]
    assert V[-1] < V[0]  # V non-increasing along the run
    checks = scenarios._lyapunov("panda", "Eq. 15", loaded, result, scenarios._slotine_li_dissipation)
    assert all(c.passed for c in checks), [c.line() for c in checks]
