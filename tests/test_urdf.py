"""URDF import (modelgen.spec.urdf): the example arm and its DH twin, fixed-joint
merging, inertial rotation, and the error messages for unsupported input."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import modelgen
from modelgen.errors import RobotSpecError
from modelgen.spec import RobotSpec
from modelgen.spec import transforms as tf
from modelgen.spec.urdf import load_urdf, parse_urdf
from modelgen.spec.yaml_robot import MAX_FILE_BYTES, load_yaml_robot

ROBOTS = Path(__file__).resolve().parent.parent / "examples" / "robots"
ARM_URDF = ROBOTS / "arm3_dh.urdf"
ARM_YAML = ROBOTS / "arm3_urdf_twin.yaml"
TOL = 1e-12


# -- a small independent numpy forward kinematics ------------------------------------------------
def _f(M: sp.Matrix) -> np.ndarray:
    return np.array([[float(x) for x in row] for row in M.tolist()], dtype=float)


def _motion(jtype: str, axis: np.ndarray, q: float) -> np.ndarray:
    T = np.eye(4)
    if jtype == "prismatic":
        T[:3, 3] = axis * q
        return T
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    T[:3, :3] = np.eye(3) + np.sin(q) * K + (1 - np.cos(q)) * K @ K
    return T


class _FK:
    """World-frame link quantities of a RobotSpec: T = base · Π pre·Motion·post."""

    def __init__(self, robot: RobotSpec):
        self.base = _f(robot.base)
        self.joints = []
        for j in robot.joints:
            axis = np.array([float(a) for a in j.axis])
            self.joints.append(
                dict(
                    type=j.type,
                    pre=_f(j.pre),
                    post=_f(j.post),
                    axis=axis,
                    mass=float(j.inertial.mass),
                    com=np.array([float(c) for c in j.inertial.com]),
                    inertia=_f(j.inertial.tensor()),
                )
            )
        self.gravity = np.array([float(g) for g in robot.gravity])

    def links(self, q: np.ndarray) -> list[dict[str, np.ndarray | float | str]]:
        T = self.base
        out = []
        for j, qi in zip(self.joints, q, strict=True):
            Tp = T @ j["pre"]
            axis_w = Tp[:3, :3] @ j["axis"]
            point_w = Tp[:3, 3].copy()
            T = Tp @ _motion(j["type"], j["axis"], qi) @ j["post"]
            R = T[:3, :3]
            out.append(
                dict(
                    type=j["type"],
                    mass=j["mass"],
                    com=R @ j["com"] + T[:3, 3],
                    inertia=R @ j["inertia"] @ R.T,
                    axis=axis_w,
                    point=point_w,
                )
            )
        return out

    def dynamics(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Mass matrix D(q) and gravity vector phi(q) from the link Jacobians."""
        links = self.links(q)
        n = len(links)
        D = np.zeros((n, n))
        phi = np.zeros(n)
        for i, link in enumerate(links):
            Jv = np.zeros((3, n))
            Jw = np.zeros((3, n))
            for k in range(i + 1):
                ax, pt = links[k]["axis"], links[k]["point"]
                if links[k]["type"] == "prismatic":
                    Jv[:, k] = ax
                else:
                    Jv[:, k] = np.cross(ax, link["com"] - pt)
                    Jw[:, k] = ax
            D += link["mass"] * Jv.T @ Jv + Jw.T @ link["inertia"] @ Jw
            phi -= link["mass"] * Jv.T @ self.gravity
        return D, phi


@pytest.fixture(scope="module")
def arm_urdf() -> RobotSpec:
    return load_urdf(ARM_URDF)


@pytest.fixture(scope="module")
def arm_yaml() -> RobotSpec:
    return load_yaml_robot(ARM_YAML)


def _configurations(n: int, count: int = 25, seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, size=(count, n))


# -- (a) the URDF and its DH twin ----------------------------------------------------------------
def test_example_structure(arm_urdf: RobotSpec) -> None:
    assert arm_urdf.name == "arm3_urdf"
    assert [j.name for j in arm_urdf.joints] == ["waist", "shoulder", "elbow"]
    assert [j.link_name for j in arm_urdf.joints] == ["turret", "upper_arm", "forearm"]
    assert all(j.type == "revolute" for j in arm_urdf.joints)
    assert all(j.post == sp.eye(4) for j in arm_urdf.joints)
    assert arm_urdf.regressor == "standard" and arm_urdf.parameters == {}
    assert arm_urdf.source == str(ARM_URDF)
    # Elbow housing merged into the upper arm, tool into the forearm; exact sums.
    assert [j.inertial.mass for j in arm_urdf.joints] == [
        sp.Rational("4.2"),
        sp.Rational("3.9"),
        sp.Rational("2.5"),
    ]
    # The elbow axis "0 0 -1" is kept (not flipped), and pi in rpy is exact.
    assert arm_urdf.joints[2].axis == (0, 0, -1)
    assert arm_urdf.joints[0].limits == {"lower": -2.9, "upper": 2.9, "velocity": 2.0, "effort": 80.0}
    # Fixed base: base_mount (translation 0.1 -0.05 0.02) accumulated into the waist pre.
    assert tf.position(arm_urdf.joints[0].pre) == sp.Matrix(
        [sp.Rational(1, 10), -sp.Rational(1, 20), sp.Rational(22, 100)]
    )


def test_urdf_and_dh_twin_are_the_same_robot(arm_urdf: RobotSpec, arm_yaml: RobotSpec) -> None:
    fk_u, fk_y = _FK(arm_urdf), _FK(arm_yaml)
    assert arm_urdf.dof == arm_yaml.dof == 3
    np.testing.assert_allclose(fk_u.gravity, fk_y.gravity, rtol=0, atol=TOL)
    configurations = _configurations(3)
    configurations[0] = 0.0
    for q in configurations:
        for i, (lu, ly) in enumerate(zip(fk_u.links(q), fk_y.links(q), strict=True)):
            where = f"link {i} at q={q}"
            assert lu["mass"] == pytest.approx(ly["mass"], rel=0, abs=TOL), where
            np.testing.assert_allclose(lu["com"], ly["com"], rtol=0, atol=TOL, err_msg=where)
            np.testing.assert_allclose(lu["inertia"], ly["inertia"], rtol=0, atol=TOL, err_msg=where)
            np.testing.assert_allclose(lu["axis"], ly["axis"], rtol=0, atol=TOL, err_msg=where)
            # The joint anchor points differ (URDF: joint origin, DH: frame i-1 origin) but lie
            # on the same axis line.
            offset = lu["point"] - ly["point"]
            np.testing.assert_allclose(np.cross(offset, lu["axis"]), 0.0, rtol=0, atol=TOL, err_msg=where)


def test_twin_matches_pinocchio() -> None:
    """Independent reference: Pinocchio's own URDF parser, CRBA and gravity vs. our specs."""
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromUrdf(str(ARM_URDF))
    data = model.createData()
    assert model.nq == 3
    fks = [_FK(load_urdf(ARM_URDF)), _FK(load_yaml_robot(ARM_YAML))]
    for q in _configurations(3, count=20, seed=11):
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.computeGeneralizedGravity(model, data, q)
        for fk in fks:
            D, phi = fk.dynamics(q)
            np.testing.assert_allclose(D, M, rtol=1e-10, atol=1e-12)
            np.testing.assert_allclose(phi, g, rtol=1e-10, atol=1e-12)


def test_twin_dynamics_agree(arm_urdf: RobotSpec, arm_yaml: RobotSpec) -> None:
    """Same D(q), C(q, q̇)·q̇ and φ(q) from the derivation for both descriptions."""
    nu = modelgen.numeric(modelgen.derive(arm_urdf))
    ny = modelgen.numeric(modelgen.derive(arm_yaml))
    fk = _FK(arm_urdf)
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 3)
        qd = rng.uniform(-2, 2, 3)
        Du, Dy = np.asarray(nu.D(q)), np.asarray(ny.D(q))
        np.testing.assert_allclose(Du, Dy, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(nu.C(q, qd) @ qd, ny.C(q, qd) @ qd, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(np.ravel(nu.phi(q)), np.ravel(ny.phi(q)), rtol=1e-9, atol=1e-12)
        D_ref, phi_ref = fk.dynamics(q)
        np.testing.assert_allclose(Du, D_ref, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(np.ravel(nu.phi(q)), phi_ref, rtol=1e-9, atol=1e-12)


# -- small URDF builders -------------------------------------------------------------------------
def _urdf(body: str, name: str = "r") -> str:
    return f'<?xml version="1.0"?>\n<robot name="{name}">\n{body}\n</robot>\n'


def _link(name: str, mass: str = "1", inertia: str = "0.1 0.1 0.1 0 0 0", origin: str = "") -> str:
    keys = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
    attrs = " ".join(f'{k}="{v}"' for k, v in zip(keys, inertia.split(), strict=True))
    return f'<link name="{name}"><inertial>{origin}<mass value="{mass}"/><inertia {attrs}/></inertial></link>'


def _joint(name: str, parent: str, child: str, jtype: str = "revolute", inner: str = "") -> str:
    axis = '<axis xyz="0 0 1"/>' if jtype != "fixed" and "<axis" not in inner else ""
    return f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>{inner}{axis}</joint>'


def _tensor(inertial: modelgen.Inertial) -> list[list[sp.Expr]]:
    return inertial.tensor().tolist()


# -- (b) fixed-joint merging ---------------------------------------------------------------------
def test_fixed_joint_merge_two_masses_by_hand() -> None:
    text = _urdf(
        '<link name="base"/>'
        + _joint("j1", "base", "a")
        + _link("a", "2", "0.001 0.002 0.003 0 0 0", '<origin xyz="0.5 0 0"/>')
        + _joint("f1", "a", "b", "fixed", '<origin xyz="1 0.3 0"/>')
        + _link("b", "1", "0.004 0.005 0.006 0 0 0")
    )
    robot = parse_urdf(text)
    assert robot.dof == 1
    inertial = robot.joints[0].inertial
    # By hand: M = 3, c = (2·0.5 + 1·1, 1·0.3, 0)/3 = (2/3, 1/10, 0);
    # d1 = c1 - c = (-1/6, -1/10, 0), d2 = (1/3, 1/5, 0);
    # I = ΣI_k + Σ m_k (|d_k|² E - d_k d_kᵀ).
    F = Fraction
    m1, m2 = F(2), F(1)
    d1, d2 = (F(-1, 6), F(-1, 10), F(0)), (F(1, 3), F(1, 5), F(0))
    ixx = F(1, 1000) + F(4, 1000) + m1 * (d1[1] ** 2) + m2 * (d2[1] ** 2)
    iyy = F(2, 1000) + F(5, 1000) + m1 * (d1[0] ** 2) + m2 * (d2[0] ** 2)
    izz = F(3, 1000) + F(6, 1000) + m1 * (d1[0] ** 2 + d1[1] ** 2) + m2 * (d2[0] ** 2 + d2[1] ** 2)
    ixy = -(m1 * d1[0] * d1[1] + m2 * d2[0] * d2[1])
    assert ixy == F(-1, 10)
    assert inertial.mass == 3
    assert inertial.com == (sp.Rational(2, 3), sp.Rational(1, 10), 0)
    expected = [sp.Rational(x.numerator, x.denominator) for x in (ixx, iyy, izz, ixy)] + [0, 0]
    assert list(inertial.inertia) == expected


def test_fixed_chain_between_and_after_moving_joints() -> None:
    """Fixed joints between moving joints go into the next pre; a fixed chain at the tip,
    with a quarter-turn rpy, merges into the last moving link."""
    quarter = "1.5707963267948966"
    text = _urdf(
        '<link name="world"/>'
        + _joint("mount", "world", "base", "fixed", '<origin xyz="0 0 0.5"/>')
        + _link("base", "100")  # fixed base: ignored
        + _joint("j1", "base", "a", inner='<origin xyz="0 0 0.25"/>')
        + _link("a", "1", "0.01 0.01 0.01 0 0 0")
        + _joint("spacer", "a", "s", "fixed", f'<origin xyz="0.5 0 0" rpy="{quarter} 0 0"/>')
        + _link("s", "1", "0.01 0.02 0.03 0 0 0")
        + _joint("j2", "s", "b", inner='<origin xyz="0 0 0.125"/>')
        + _link("b", "2", "0.01 0.01 0.01 0 0 0")
        + _joint("f1", "b", "c", "fixed", '<origin xyz="1 0 0"/>')
        + '<link name="c"/>'  # massless link in the middle of the fixed chain
        + _joint("f2", "c", "d", "fixed", f'<origin xyz="0 0 0" rpy="0 0 {quarter}"/>')
        + _link("d", "2", "0.01 0.02 0.03 0 0 0", '<origin xyz="0.5 0 0"/>')
    )
    robot = parse_urdf(text)
    j1, j2 = robot.joints
    assert j1.pre == tf.translation(0, 0, sp.Rational(3, 4))
    assert j2.pre == tf.translation(sp.Rational(1, 2), 0, 0) * tf.rot_x(sp.pi / 2) * tf.translation(
        0, 0, sp.Rational(1, 8)
    )
    # Link a + spacer s (rotated by 90° about x: iyy <-> izz) at (0.5, 0, 0).
    a = j1.inertial
    assert a.mass == 2 and a.com == (sp.Rational(1, 4), 0, 0)
    half = 2 * sp.Rational(1, 4) ** 2  # Σ m d² = 1 · 0.25² + 1 · 0.25²
    assert list(a.inertia) == [
        sp.Rational(2, 100),
        sp.Rational(4, 100) + half,
        sp.Rational(3, 100) + half,
        0,
        0,
        0,
    ]
    # Link b + d: d's com at (1, 0, 0) + Rz(90°)·(0.5, 0, 0) = (1, 0.5, 0), tensor ixx <-> iyy.
    b = j2.inertial
    assert b.mass == 4 and b.com == (sp.Rational(1, 2), sp.Rational(1, 4), 0)
    # d_b = (-1/2, -1/4, 0), d_d = (1/2, 1/4, 0), both with mass 2.
    assert list(b.inertia) == [
        sp.Rational(1, 100) + sp.Rational(2, 100) + 4 * sp.Rational(1, 16),
        sp.Rational(1, 100) + sp.Rational(1, 100) + 4 * sp.Rational(1, 4),
        sp.Rational(1, 100) + sp.Rational(3, 100) + 4 * (sp.Rational(1, 4) + sp.Rational(1, 16)),
        -4 * sp.Rational(1, 2) * sp.Rational(1, 4),
        0,
        0,
    ]


def test_massless_link_is_allowed_before_one_with_mass() -> None:
    text = '<link name="base"/>' + _joint("j1", "base", "a") + '<link name="a"/>' + _joint("j2", "a", "b") + _link("b")
    robot = parse_urdf(_urdf(text))
    assert robot.joints[0].inertial.mass == 0
    assert robot.joints[0].inertial.inertia == (0,) * 6


def test_a_joint_that_moves_no_mass_is_refused() -> None:
    """D would be singular: one line naming the link, not a Cholesky traceback later."""
    text = '<link name="base"/>' + _joint("j1", "base", "a") + _link("a") + _joint("j2", "a", "b") + '<link name="b"/>'
    with pytest.raises(RobotSpecError, match=r"link\[b\]\.inertial: expected mass or inertia .*joint j2 moves nothing"):
        parse_urdf(_urdf(text))


# -- (c) inertial origin rotation ----------------------------------------------------------------
def test_inertial_rpy_quarter_turn_swaps_ixx_iyy() -> None:
    origin = '<origin xyz="0.1 0.2 0.3" rpy="0 0 1.5707963267948966"/>'
    text = _urdf('<link name="base"/>' + _joint("j1", "base", "a") + _link("a", "2", "1 2 3 0 0 0", origin))
    inertial = parse_urdf(text).joints[0].inertial
    assert inertial.inertia == (2, 1, 3, 0, 0, 0)  # exact: the quarter turn is pi/2
    assert inertial.com == (sp.Rational(1, 10), sp.Rational(1, 5), sp.Rational(3, 10))


def test_inertial_rpy_general_rotation() -> None:
    origin = '<origin xyz="0 0 0" rpy="0.3 -0.7 1.1"/>'
    text = _urdf('<link name="base"/>' + _joint("j1", "base", "a") + _link("a", "2", "1 2 2.5 0.1 -0.2 0.05", origin))
    tensor = _f(parse_urdf(text).joints[0].inertial.tensor())
    R = _f(tf.rpy(0.3, -0.7, 1.1))[:3, :3]
    I0 = np.array([[1, 0.1, -0.2], [0.1, 2, 0.05], [-0.2, 0.05, 2.5]])
    np.testing.assert_allclose(tensor, R @ I0 @ R.T, rtol=0, atol=1e-14)


def test_axis_is_normalised_exactly() -> None:
    text = _urdf(
        '<link name="base"/>'
        + _joint("j1", "base", "a", inner='<axis xyz="1 1 0"/>')
        + _link("a")
        + _joint("j2", "a", "b", "prismatic", '<axis xyz="0 0 -2.5"/>')
        + _link("b")
    )
    j1, j2 = parse_urdf(text).joints
    assert j1.axis == (sp.sqrt(2) / 2, sp.sqrt(2) / 2, 0)
    assert j2.axis == (0, 0, -1) and j2.type == "prismatic"


def test_default_axis_is_x() -> None:
    text = _urdf(
        '<link name="base"/><joint name="j1" type="revolute"><parent link="base"/>'
        '<child link="a"/></joint>' + _link("a")
    )
    assert parse_urdf(text).joints[0].axis == (1, 0, 0)


# -- (e) continuous joints, gravity --------------------------------------------------------------
def test_continuous_joint_is_revolute() -> None:
    inner = '<limit lower="-1" upper="1" velocity="3" effort="10"/>'
    text = _urdf('<link name="base"/>' + _joint("j1", "base", "a", "continuous", inner) + _link("a"))
    joint = parse_urdf(text).joints[0]
    assert joint.type == "revolute"
    assert joint.limits == {"velocity": 3.0, "effort": 10.0}  # URDF ignores lower/upper here


def test_gravity_default_and_override(tmp_path: Path) -> None:
    text = _urdf('<link name="base"/>' + _joint("j1", "base", "a") + _link("a"))
    assert parse_urdf(text).gravity == (0, 0, sp.Rational(-981, 100))
    assert parse_urdf(text, gravity=(0.0, -9.81, 0.0)).gravity == (0, sp.Rational(-981, 100), 0)
    path = tmp_path / "one.urdf"
    path.write_text(text)
    assert modelgen.load_robot(path, gravity=(0, 0, -1.62)).gravity == (0, 0, sp.Rational("-1.62"))
    with pytest.raises(RobotSpecError, match=r"gravity\[1\]"):
        parse_urdf(text, gravity=(0.0, float("nan"), 0.0))


# -- (d) errors ----------------------------------------------------------------------------------
_CHAIN = '<link name="base"/>' + _joint("j1", "base", "a") + _link("a")

ERROR_CASES = {
    "two_parents": (
        _CHAIN + _link("b") + _joint("j2", "a", "b") + _joint("j3", "base", "b"),
        ["link[b]", "parent", "j2 and j3"],
    ),
    "cycle_without_root": (
        _link("a") + _link("b") + _joint("j1", "a", "b") + _joint("j2", "b", "a"),
        ["robot", "root link", "cycle"],
    ),
    "detached_cycle": (
        _CHAIN + _link("c") + _link("d") + _joint("j2", "c", "d") + _joint("j3", "d", "c"),
        ["robot", "cycle", "j2, j3"],
    ),
    "two_roots": (_CHAIN + _link("x"), ["robot", "exactly one root link", "base, x"]),
    "self_loop": (_CHAIN + _joint("j2", "a", "a"), ["joint[j2]", "cycle"]),
    "undeclared_link": (_CHAIN + _joint("j2", "a", "ghost"), ["joint[j2].child", "declared", "ghost"]),
    "floating": (
        _CHAIN + _joint("free", "a", "b", "floating") + _link("b"),
        ["joint[free].type", "floating"],
    ),
    "planar": (_CHAIN + _joint("pl", "a", "b", "planar") + _link("b"), ["joint[pl].type", "planar"]),
    "mimic_of_a_fixed_joint": (
        _CHAIN
        + _joint("f", "a", "b", "fixed")
        + _link("b")
        + _joint("m", "b", "c", inner='<mimic joint="f"/>')
        + _link("c"),
        ["joint[m].mimic.joint", "moving joint", "'f'"],
    ),
    "unknown_type": (_CHAIN + _joint("k", "a", "b", "ball") + _link("b"), ["joint[k].type", "'ball'"]),
    "only_fixed": (
        '<link name="base"/>' + _joint("f", "base", "a", "fixed") + _link("a"),
        ["robot", "revolute"],
    ),
    "non_numeric_xyz": (
        _CHAIN + _joint("elbow", "a", "b", inner='<origin xyz="0 abc 0"/>') + _link("b"),
        ["joint[elbow].origin.xyz", "3 finite numbers", "abc"],
    ),
    "nan_rpy": (
        _CHAIN + _joint("elbow", "a", "b", inner='<origin rpy="0 nan 0"/>') + _link("b"),
        ["joint[elbow].origin.rpy", "finite"],
    ),
    "overflow_xyz": (
        _CHAIN + _joint("elbow", "a", "b", inner='<origin xyz="0 1e400 0"/>') + _link("b"),
        ["joint[elbow].origin.xyz", "finite"],
    ),
    "python_expression": (
        _CHAIN + _joint("elbow", "a", "b", inner="<origin xyz=\"0 __import__('os') 0\"/>") + _link("b"),
        ["joint[elbow].origin.xyz"],
    ),
    "two_numbers": (
        _CHAIN + _joint("elbow", "a", "b", inner='<origin xyz="0 1"/>') + _link("b"),
        ["joint[elbow].origin.xyz", "3 finite numbers"],
    ),
    "zero_axis": (
        _CHAIN + _joint("elbow", "a", "b", inner='<axis xyz="0 0 0"/>') + _link("b"),
        ["joint[elbow].axis.xyz", "non-zero"],
    ),
    "negative_mass": (
        '<link name="base"/>' + _joint("j1", "base", "arm") + _link("arm", "-1.5"),
        ["link[arm].inertial.mass.value", "non-negative", "-1.5"],
    ),
    "non_numeric_inertia": (
        '<link name="base"/>' + _joint("j1", "base", "arm") + _link("arm", "1", "0.1 x 0.1 0 0 0"),
        ["link[arm].inertial.inertia.iyy"],
    ),
    "missing_mass": (
        '<link name="base"/>'
        + _joint("j1", "base", "arm")
        + '<link name="arm"><inertial><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>'
        "</inertial></link>",
        ["link[arm].inertial.mass"],
    ),
    "inertia_not_physical": (
        '<link name="base"/>' + _joint("j1", "base", "arm") + _link("arm", "1", "0.1 0.1 1 0 0 0"),
        ["joints[0].link.inertia", "triangle"],
    ),
    "names_that_map_alike": (
        '<link name="base"/>'
        + _joint("elbow-joint", "base", "a")
        + _link("a")
        + _joint("elbow_joint", "a", "b")
        + _link("b"),
        ["joint[elbow_joint].name", "distinct C identifiers", "'elbow_joint', as joint elbow-joint does"],
    ),
    "duplicate_link": (_CHAIN + _link("a"), ["link[a]", "once"]),
    "duplicate_joint": (_CHAIN + _joint("j1", "a", "b") + _link("b"), ["joint[j1]", "once"]),
    "limits_reversed": (
        _CHAIN + _joint("el", "a", "b", inner='<limit lower="1" upper="-1"/>') + _link("b"),
        ["joint[el].limit", "lower <= upper"],
    ),
    "limit_not_number": (
        _CHAIN + _joint("el", "a", "b", inner='<limit lower="-1" upper="x"/>') + _link("b"),
        ["joint[el].limit.upper"],
    ),
}


@pytest.mark.parametrize("case", sorted(ERROR_CASES))
def test_errors_name_file_and_field(case: str, tmp_path: Path) -> None:
    body, fragments = ERROR_CASES[case]
    path = tmp_path / f"{case}.urdf"
    path.write_text(_urdf(body))
    with pytest.raises(RobotSpecError) as info:
        load_urdf(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(str(path) + ": ")
    for fragment in fragments:
        assert fragment in message, (fragment, message)


@pytest.mark.parametrize(
    ("text", "fragments"),
    [
        (
            '<?xml version="1.0"?>\n<!DOCTYPE robot [\n<!ENTITY a "aaaaaaaaaa">\n]>\n<robot name="r"/>',
            ["line 2", "DOCTYPE"],
        ),
        ('<?xml version="1.0"?>\n<robot name="r">\n<!ENTITY x "y">\n</robot>', ["line 3", "ENTITY"]),
        ('<robot name="r">\n<link name="a">\n</robot>', ["line 3", "well-formed XML"]),
        ("", ["well-formed XML"]),
        ('<model name="r"/>', ["<root>", "<robot>"]),
        (_urdf(_CHAIN).replace('<robot name="r">', "<robot>"), ["robot.name", "a robot name"]),
        (
            '<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:property name="l" value="1"/></robot>',
            ["xacro"],
        ),
    ],
)
def test_document_errors(text: str, fragments: list[str]) -> None:
    with pytest.raises(RobotSpecError) as info:
        parse_urdf(text, source="robot.urdf")
    message = str(info.value)
    assert message.startswith("robot.urdf: ") and "\n" not in message
    for fragment in fragments:
        assert fragment in message, (fragment, message)


def test_default_source_and_size_cap(tmp_path: Path) -> None:
    with pytest.raises(RobotSpecError, match=r"^<string>: "):
        parse_urdf("<robot")
    big = tmp_path / "big.urdf"
    big.write_text(_urdf(_CHAIN + "<!--" + "x" * MAX_FILE_BYTES + "-->"))
    with pytest.raises(RobotSpecError, match=r"big\.urdf: <file>: expected at most"):
        load_urdf(big)
    with pytest.raises(RobotSpecError, match=r"missing\.urdf: <file>"):
        load_urdf(tmp_path / "missing.urdf")


def test_numbers_are_exact() -> None:
    text = _urdf(
        '<link name="base"/>'
        + _joint("j1", "base", "a", inner='<origin xyz="0.4318 0 -0.15" rpy="0 0 0.1"/>')
        + _link("a", "0.7")
    )
    joint = parse_urdf(text).joints[0]
    assert tf.position(joint.pre) == sp.Matrix([sp.Rational(2159, 5000), 0, -sp.Rational(3, 20)])
    assert joint.inertial.mass == sp.Rational(7, 10)
    # Sines and cosines of angles other than quarter turns are 30-digit Floats.
    assert isinstance(joint.pre[0, 0], sp.Float)
    assert abs(joint.pre[0, 0] - sp.cos(sp.Rational(1, 10))) < sp.Float("1e-29")


@pytest.mark.parametrize(
    ("angle", "exact"),
    [
        ("1.5707963267948966", sp.pi / 2),
        ("1.570796326794897", sp.pi / 2),
        ("-3.141592653589793", -sp.pi),
        ("4.71238898038469", 3 * sp.pi / 2),
        ("0", 0),
        ("1.5708", None),
        ("0.7853981633974483", None),
    ],
)
def test_quarter_turns_are_exact(angle: str, exact: sp.Expr | None) -> None:
    text = _urdf('<link name="base"/>' + _joint("j1", "base", "a", inner=f'<origin rpy="0 0 {angle}"/>') + _link("a"))
    R = tf.rotation(parse_urdf(text).joints[0].pre)
    if exact is not None:
        assert R == tf.rotation(tf.rot_z(exact))
    else:
        assert isinstance(R[0, 0], sp.Float)
        assert abs(float(R[0, 0]) - np.cos(float(angle))) < 1e-15


def test_long_fixed_chains_stay_small() -> None:
    """Many fixed joints with generic rpy: no exponential growth of the exact expressions."""
    inertial = (
        '<inertial><origin xyz="0.1 0.2 0.3" rpy="0.3 0.2 0.1"/><mass value="1"/>'
        '<inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>'
    )
    body = '<link name="base"/>' + _joint("j1", "base", "l0") + f'<link name="l0">{inertial}</link>'
    for k in range(24):
        origin = f'<origin xyz="0.1 0.2 0.3" rpy="0.{k + 1} -0.2{k} 0.3{k}"/>'
        body += _joint(f"f{k}", f"l{k}", f"l{k + 1}", "fixed", origin) + f'<link name="l{k + 1}">{inertial}</link>'
    inertial_merged = parse_urdf(_urdf(body)).joints[0].inertial
    assert inertial_merged.mass == 25
    assert all(sp.sympify(x).count_ops() < 10 for x in (*inertial_merged.com, *inertial_merged.inertia))


def test_joint_count_cap() -> None:
    body = '<link name="l0"/>' + "".join(
        _joint(f"f{k}", f"l{k}", f"l{k + 1}", "fixed") + f'<link name="l{k + 1}"/>' for k in range(513)
    )
    with pytest.raises(RobotSpecError, match=r"robot: expected at most 512 <joint> elements"):
        parse_urdf(_urdf(body))


def test_names_that_are_not_identifiers_are_mapped_and_recorded() -> None:
    text = '<link name="base"/>' + _joint("elbow-joint", "base", "fore arm") + _link("fore arm")
    robot = parse_urdf(_urdf(text, name="2dof_planar"))
    assert (robot.name, robot.joints[0].name, robot.joints[0].link_name) == (
        "robot_2dof_planar",
        "elbow_joint",
        "fore_arm",
    )
    assert dict(robot.renamed) == {
        "robot:2dof_planar": "robot_2dof_planar",
        "joint:elbow-joint": "elbow_joint",
        "link:fore arm": "fore_arm",
    }
    assert parse_urdf(_urdf(text, name="2dof_planar")).renamed == robot.renamed  # deterministic


def test_safe_identifier() -> None:
    from modelgen.spec.urdf import safe_identifier

    assert safe_identifier("ur5 arm", "robot") == "ur5_arm"
    assert safe_identifier("3link", "link") == "link_3link"
    assert safe_identifier("int", "joint") == "int_"  # a C keyword
    assert safe_identifier("_x", "joint") == "joint__x"


def test_mimic_joints() -> None:
    """A mimic joint follows its leader: locked with it (at m q + b), or moving with it as q2 = m q1 + b."""
    mimic = '<mimic joint="j1" multiplier="2" offset="0.1"/>'
    text = (
        '<link name="base"/>'
        + _joint("j1", "base", "a")
        + _link("a")
        + _joint("j2", "a", "b").replace("</joint>", mimic + "</joint>")
        + _link("b")
    )
    text += _joint("j3", "b", "c") + _link("c")
    robot = parse_urdf(_urdf(text), lock={"j1": 0.25})
    assert [j.name for j in robot.joints] == ["j3"]
    # j1 at 0.25 and j2 at 2 * 0.25 + 0.1 about z: j3's pre is Rz(0.85) (both joints at the origin, axis z)
    pre = np.array(robot.joints[0].pre.evalf(), dtype=float)
    np.testing.assert_allclose(pre[:3, :3], _f(tf.rot_z(0.85))[:3, :3], rtol=0, atol=1e-14)


def test_mimic_joint_reduces_the_dynamics_to_its_leader() -> None:
    """Moving with its leader, q2 = 2 q1 + 0.1: the model has the coordinates (q1, q3), and its D, C, φ are those of
    the same URDF without the mimic (three coordinates) reduced by G = [[1, 0], [2, 0], [0, 1]]: Gᵀ D G, Gᵀ C G, Gᵀ φ.
    """
    mimic = '<mimic joint="j1" multiplier="2" offset="0.1"/>'
    y_axis = '<origin xyz="0.3 0 0.1" rpy="0.2 0 0"/><axis xyz="0 1 0"/>'
    body = (
        '<link name="base"/>'
        + _joint("j1", "base", "a")
        + _link("a")
        + _joint("j2", "a", "b", inner=y_axis + "MIMIC")
        + _link("b")
        + _joint("j3", "b", "c", inner=y_axis)
        + _link("c")
    )
    reduced = modelgen.numeric(modelgen.derive(parse_urdf(_urdf(body.replace("MIMIC", mimic)))))
    full = modelgen.numeric(modelgen.derive(parse_urdf(_urdf(body.replace("MIMIC", "")))))
    assert reduced.n == 2 and full.n == 3
    G = np.array([[1.0, 0.0], [2.0, 0.0], [0.0, 1.0]])
    rng = np.random.default_rng(5)
    for _ in range(3):
        q, qd, v = rng.uniform(-2, 2, 2), rng.normal(size=2), rng.normal(size=2)
        qf = G @ q + np.array([0.0, 0.1, 0.0])
        np.testing.assert_allclose(reduced.D(q), G.T @ full.D(qf) @ G, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(reduced.C(q, qd), G.T @ full.C(qf, G @ qd) @ G, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(reduced.phi(q), G.T @ full.phi(qf), rtol=1e-12, atol=1e-14)
        Y = reduced.Y(q, qd, v, qd)
        np.testing.assert_allclose(Y @ reduced.theta, G.T @ full.Y(qf, G @ qd, G @ v, G @ qd) @ full.theta, rtol=1e-12)


def test_parameters_of_renamed_links_name_the_urdf_link() -> None:
    """The plant FMU's parameter descriptions come from parametrize: a mapped name shows its URDF original."""
    from modelgen.spec import parametrize

    text = '<link name="base"/>' + _joint("elbow-joint", "base", "fore arm") + _link("fore arm")
    params = parametrize(parse_urdf(_urdf(text))).parameters
    assert params["fore_arm_mass"].description == "mass of fore_arm (URDF link 'fore arm')"
