"""Every broken robot file in ``tests/bad_robots/`` is rejected properly.

Each file is a small variation of a valid robot with ONE defect (named in the
comment on its first line).  For each of them:

* ``modelgen.load_robot`` raises :class:`modelgen.RobotSpecError` whose
  message is one line naming the file, the offending field and what was
  expected (never a raw ``KeyError``/``TypeError``/``RecursionError``);
* ``python -m modelgen check FILE`` exits with status 2, prints exactly one
  line ``modelgen: error: ...`` on stderr, no traceback, and writes nothing
  into its working directory;
* the injection payloads (which would create a marker file if anything ever
  executed them) leave no marker behind.

A few inputs are generated into ``tmp_path`` instead of being committed (the
> 1 MB file, a missing file, a directory).  Positive controls check that the
valid robots the corpus is derived from do load, so that a loader rejecting
everything cannot pass.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest
from conftest import EXAMPLES

import modelgen

REPO = Path(__file__).resolve().parents[1]
BAD_DIR = Path(__file__).resolve().parent / "bad_robots"
PLANAR2 = REPO / "examples" / "robots" / "planar2.yaml"

CLI_TIMEOUT = 60
LOAD_TIMEOUT = 30

# file name -> substring of RobotSpecError.field (a tuple: any one of them).
CASES: dict[str, str | tuple[str, ...]] = {
    # physics
    "negative_mass.yaml": "joints[1].link.mass",
    "huge_mass.yaml": "joints[0].link.mass",
    "huge_mass.urdf": "joints[0].link.mass",
    "huge_com.yaml": "joints[0].link.com[0]",
    "huge_gravity.yaml": "gravity[1]",
    # names that end up in files, C identifiers and FMU variables
    "name_trailing_newline.yaml": "name",
    "joint_name_trailing_newline.yaml": "joints[0].name",
    "parameter_named_solver_step.yaml": "parameters.solver_step",
    "parameter_named_V.yaml": "parameters.V",
    "zero_mass.yaml": "joints[0].link.mass",
    "negative_mass_parameter.yaml": "joints[0].link.mass",
    "inertia_not_psd.yaml": "joints[0].link.inertia",
    "inertia_triangle_inequality.yaml": "joints[1].link.inertia",
    "actuator_zero_resistance.yaml": "joints[0].actuator.R",
    "seventh_varying_param_negative_mass.yaml": "joints[1].link.mass",
    "complex_mass.yaml": "joints[0].link.mass",
    "division_by_zero_at_nominal.yaml": "joints[0].link.com[0]",
    # schema
    "unknown_joint_type.yaml": "joints[0].type",
    "missing_joints.yaml": "joints",
    "joint_without_link.yaml": "joints[1].link",
    "link_without_mass.yaml": "joints[0].link.mass",
    "inertia_five_numbers.yaml": "joints[0].link.inertia",
    "unknown_top_level_key.yaml": "joitns",
    "robot_name_not_identifier.yaml": "name",
    "duplicate_joint_names.yaml": "joints[1].name",
    "duplicate_mapping_key.yaml": ("line", "joints[0].link"),
    "empty_file.yaml": "<root>",
    "limits_lower_above_upper.yaml": "joints[0].limits",
    "steps_times_not_increasing.yaml": "parameters.M2.varies.times",
    "steps_wrong_value_count.yaml": "parameters.M2.varies.values",
    "varying_param_in_planar_length.yaml": "geometry",
    "varying_param_in_dh_a.yaml": "joints[0] geometry",
    "varying_param_in_base.yaml": "base",
    # values
    "mass_not_a_number.yaml": "joints[0].link.mass",
    "param_value_string.yaml": "parameters.l1.value",
    "com_list_in_number.yaml": "joints[0].link.com[0]",
    "mass_boolean.yaml": "joints[1].link.mass",
    "mass_null.yaml": "joints[1].link.mass",
    "mass_nan.yaml": "joints[0].link.mass",
    "param_inf.yaml": "parameters.l2.value",
    "inertia_negative_inf.yaml": "joints[1].link.inertia.iyy",
    "huge_integer_value.yaml": "parameters.M1.value",
    "unknown_name_in_expression.yaml": "joints[1].link.mass",
    "exponent_too_large.yaml": "joints[0].planar.length",
    "exponent_tower.yaml": "joints[0].link.mass",
    # names
    "param_name_digit_first.yaml": "parameters.1abc",
    "param_name_dash.yaml": "parameters.a-b",
    "param_name_space.yaml": "parameters.a b",
    "param_name_newline.yaml": "parameters.a",
    "param_name_c_keyword.yaml": "parameters.double",
    "reserved_name_q1.yaml": "parameters.q1",
    "reserved_name_t.yaml": "parameters.t",
    "reserved_name_m_1.yaml": "parameters.m_1",
    # injection attempts
    "inject_import_os_system.yaml": "joints[0].link.mass",
    "inject_dunder_class.yaml": "joints[0].link.mass",
    "inject_subscript.yaml": "joints[0].link.mass",
    "inject_lambda.yaml": "joints[0].link.mass",
    "inject_open.yaml": "joints[0].link.com[0]",
    "inject_eval.yaml": "joints[0].planar.length",
    "inject_param_name.yaml": "parameters.__import__",
    "inject_python_tag.yaml": "line",
    # YAML structure
    "alias_bomb.yaml": "<yaml>",
    "deep_nesting.yaml": ("<yaml>", "line", "joints[0].link.mass"),
    # files
    "unsupported_suffix.txt": "<file>",
    "not_utf8.yaml": "<file>",
    # URDF
    "urdf_floating_joint.urdf": "joint[elbow].type",
    "urdf_doctype_entity.urdf": "line",
    "urdf_malformed.urdf": "line",
    "urdf_non_numeric_origin.urdf": "joint[elbow].origin.xyz",
    "urdf_negative_mass.urdf": "link[link2].inertial.mass",
    "urdf_inertia_nan.urdf": "link[link1].inertial.inertia.ixx",
}

# Marker files the payloads would create (relative to the working directory).
INJECTION_MARKERS: dict[str, tuple[str, ...]] = {
    "inject_import_os_system.yaml": ("pwned_os_system",),
    "inject_open.yaml": ("pwned_open",),
    "inject_eval.yaml": ("pwned_eval",),
    "inject_param_name.yaml": ("pwned_param_name",),
    "inject_python_tag.yaml": ("pwned_python_tag",),
}

# Files that may hang a buggy loader: load them in a child process with a timeout.
IN_SUBPROCESS = {"exponent_tower.yaml"}


def _huge(suffix: str) -> Callable[[Path], None]:
    def make(path: Path) -> None:
        # A valid robot padded with comments to just over 1 MB.
        if suffix == ".urdf":
            text, pad = URDF_VALID, "<!--" + "x" * 93 + "-->\n"
        else:
            text, pad = PLANAR2.read_text(encoding="utf-8"), "#" + "x" * 99 + "\n"
        path.write_text(text + pad * 10_500, encoding="utf-8")
        assert path.stat().st_size > 1_000_000

    return make


def _directory(path: Path) -> None:
    path.mkdir()


def _missing(path: Path) -> None:
    pass


# Inputs generated into tmp_path: name -> (maker, field substring).
GENERATED: dict[str, tuple[Callable[[Path], None], str]] = {
    "huge_file.yaml": (_huge(".yaml"), "<file>"),
    "huge_file.urdf": (_huge(".urdf"), "<file>"),
    "a_directory.yaml": (_directory, "<file>"),
    "does_not_exist.yaml": (_missing, "<file>"),
}

# The valid robots the corpus is derived from (besides examples/robots/planar2.yaml).
DH_VALID = """\
name: dh2
gravity: [0, 0, -9.81]
parameters:
  a1: {value: 0.5, unit: m}
  a2: {value: 0.4, unit: m}
  m1: {value: 2.0, unit: kg}
  m2: {value: 1.5, unit: kg}
joints:
  - name: j1
    type: revolute
    dh: {a: a1, alpha: 0, d: 0, theta: 0}
    link:
      mass: m1
      com: [-0.25, 0, 0]
      inertia: [0.01, 0.05, 0.05, 0, 0, 0]
  - name: j2
    type: revolute
    dh: {a: a2, alpha: 0, d: 0, theta: 0}
    link:
      mass: m2
      com: [-0.2, 0, 0]
      inertia: [0.01, 0.03, 0.03, 0, 0, 0]
"""

URDF_VALID = """\
<robot name="arm2">
  <link name="base_link"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" iyy="0.083" izz="0.083" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" iyy="0.083" izz="0.083" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="10" velocity="2"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="10" velocity="2"/>
  </joint>
</robot>
"""

ALL_CASES = sorted(CASES) + sorted(GENERATED)


# -- helpers -------------------------------------------------------------------------
def _alternatives(name: str) -> tuple[str, ...]:
    expected = GENERATED[name][1] if name in GENERATED else CASES[name]
    return (expected,) if isinstance(expected, str) else expected


def _input_path(name: str, tmp_path: Path) -> Path:
    """The file to load: the committed corpus file, or one generated into tmp_path/in."""
    if name not in GENERATED:
        return BAD_DIR / name
    indir = tmp_path / "in"
    indir.mkdir(exist_ok=True)
    path = indir / name
    GENERATED[name][0](path)
    return path


def _workdir(tmp_path: Path) -> Path:
    work = tmp_path / "cwd"
    work.mkdir(exist_ok=True)
    return work


def _tree(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), env.get("PYTHONPATH", "")]))
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def _run(args: list[str], cwd: Path, timeout: int) -> subprocess.CompletedProcess[str]:
    try:
        return subprocess.run(
            args,
            cwd=cwd,
            env=_env(),
            capture_output=True,
            text=True,
            encoding="utf-8",
            errors="replace",
            timeout=timeout,
            check=False,
        )
    except subprocess.TimeoutExpired:
        pass  # fail outside the handler, without the chained TimeoutExpired traceback
    pytest.fail(f"{args[-1]}: no answer within {timeout} s (the loader hangs on this input)")


_CHILD = """\
import json, sys
import modelgen
try:
    modelgen.load_robot(sys.argv[1])
except modelgen.RobotSpecError as exc:
    print(json.dumps({"kind": "RobotSpecError", "message": str(exc), "field": exc.field}))
except BaseException as exc:
    print(json.dumps({"kind": type(exc).__name__, "message": str(exc)[:200], "field": None}))
else:
    print(json.dumps({"kind": "accepted", "message": "", "field": None}))
"""


def _load_error(path: Path, name: str, work: Path) -> tuple[str, str]:
    """(message, field) of the RobotSpecError raised by load_robot(path)."""
    if name in IN_SUBPROCESS:
        proc = _run([sys.executable, "-c", _CHILD, str(path)], work, LOAD_TIMEOUT)
        result = json.loads(proc.stdout.strip().splitlines()[-1])
        if result["kind"] == "accepted":
            pytest.fail(f"{name}: load_robot accepted a broken file")
        assert result["kind"] == "RobotSpecError", f"{name}: raised {result['kind']}: {result['message']}"
        return result["message"], result["field"]
    try:
        modelgen.load_robot(path)
    except modelgen.RobotSpecError as exc:
        return str(exc), exc.field
    pytest.fail(f"{name}: load_robot accepted a broken file")


def _assert_no_markers(name: str, *dirs: Path) -> None:
    for marker in INJECTION_MARKERS.get(name, ()):
        for d in (*dirs, REPO, BAD_DIR, REPO / "tests"):
            assert not (d / marker).exists(), f"{name}: payload executed, {d / marker} was created"


# -- the corpus itself ---------------------------------------------------------------
def test_corpus_matches_table() -> None:
    on_disk = {p.name for p in BAD_DIR.iterdir() if p.is_file()}
    assert on_disk == set(CASES), f"untabled: {on_disk - set(CASES)}, missing: {set(CASES) - on_disk}"
    assert len(on_disk) >= 24
    assert set(INJECTION_MARKERS) <= set(CASES)
    assert IN_SUBPROCESS <= set(CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_corpus_file_says_what_is_broken(name: str) -> None:
    first = (BAD_DIR / name).read_bytes().split(b"\n", 1)[0].decode("ascii")
    assert first.startswith(("# BROKEN: ", "<!-- BROKEN: ")), first


def test_corpus_files_are_small() -> None:
    for path in BAD_DIR.iterdir():
        assert path.stat().st_size < 100_000, path.name


# -- positive controls ---------------------------------------------------------------
def test_valid_planar2_loads() -> None:
    robot = modelgen.load_robot(PLANAR2)
    assert robot.name == "planar2"
    assert robot.dof == 2


@pytest.mark.parametrize(("filename", "text"), [("dh2.yaml", DH_VALID), ("arm2.urdf", URDF_VALID)])
def test_valid_base_robots_load(tmp_path: Path, filename: str, text: str) -> None:
    path = tmp_path / filename
    path.write_text(text, encoding="utf-8")
    robot = modelgen.load_robot(path)
    assert robot.dof == 2


def test_valid_planar2_with_yml_suffix_loads(tmp_path: Path) -> None:
    path = tmp_path / "planar2.yml"
    path.write_text(PLANAR2.read_text(encoding="utf-8"), encoding="utf-8")
    assert modelgen.load_robot(path).dof == 2


def test_cli_accepts_valid_planar2(tmp_path: Path) -> None:
    work = _workdir(tmp_path)
    proc = _run([sys.executable, "-m", "modelgen", "check", str(PLANAR2)], work, 300)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr
    assert _tree(work) == []


# -- rejection -----------------------------------------------------------------------
@pytest.mark.parametrize("name", ALL_CASES)
def test_load_robot_rejects(name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = _input_path(name, tmp_path)
    work = _workdir(tmp_path)
    monkeypatch.chdir(work)
    before = _tree(tmp_path)
    message, field = _load_error(path, name, work)
    assert "\n" not in message and "\r" not in message, f"not one line: {message!r}"
    assert str(path) in message
    assert "expected" in message
    alternatives = _alternatives(name)
    assert any(a in field for a in alternatives), f"field {field!r} lacks {alternatives}: {message}"
    assert any(a in message for a in alternatives)
    assert _tree(tmp_path) == before
    _assert_no_markers(name, work, tmp_path)


@pytest.mark.parametrize("name", ALL_CASES)
def test_cli_rejects(name: str, tmp_path: Path) -> None:
    path = _input_path(name, tmp_path)
    work = _workdir(tmp_path)
    before = _tree(tmp_path)
    proc = _run([sys.executable, "-m", "modelgen", "check", str(path)], work, CLI_TIMEOUT)
    output = proc.stdout + proc.stderr
    assert "Traceback" not in output, output
    assert proc.returncode == 2, f"exit {proc.returncode}: {output}"
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].strip(), f"stderr is not one line: {proc.stderr!r}"
    assert lines[0].startswith("modelgen: error: "), lines[0]
    assert path.name in lines[0]
    assert "expected" in lines[0]
    assert any(a in lines[0] for a in _alternatives(name)), lines[0]
    assert "pwned" not in proc.stdout
    assert _tree(tmp_path) == before, "the CLI wrote files"
    _assert_no_markers(name, work, tmp_path)


@pytest.mark.parametrize("name", sorted(INJECTION_MARKERS))
def test_injection_markers_would_be_detected(name: str) -> None:
    """Each payload really names its marker (so the absence checks mean something)."""
    text = (BAD_DIR / name).read_text(encoding="utf-8")
    for marker in INJECTION_MARKERS[name]:
        assert marker in text


@pytest.mark.parametrize("name", ["solver_step", "V", "KD", "theta_star"])
@pytest.mark.parametrize("command", ["check", "generate"])
def test_a_parameter_named_like_a_generated_variable(tmp_path, capsys, name: str, command: str) -> None:
    """A robot parameter named like a variable the FMUs declare themselves (the plant's solver_step, the
    controllers' output V, the gains KD) is one line naming the file and the field, exit 2, nothing written —
    from `check` as from `generate` (before, generate wrote an FMU that failed fmpy validate)."""
    import re

    from modelgen.cli import main

    text = (EXAMPLES / "planar2.yaml").read_text()
    robot = tmp_path / "planar2.yaml"
    robot.write_text(re.sub(r"\bM1\b", name, text))
    out = tmp_path / "out"
    extra = ["--out", str(out), "--fmi", "2", "--quiet"] if command == "generate" else []
    assert main([command, str(robot), *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{robot}: parameters.{name}: expected a name the generated FMUs" in err, err
    assert not out.exists() and list(tmp_path.iterdir()) == [robot]


def test_the_reserved_fmu_names_are_those_the_components_declare() -> None:
    """FMU_VARIABLE_NAMES holds every unindexed name the plant, controller and motor-PD FMUs declare for the
    example robots, apart from the robot's own parameters and the names made from its links and joints."""
    from modelgen.evaluation import numeric
    from modelgen.fmu.controllers import LAWS, STRUCTURES, controller_component
    from modelgen.fmu.joint_pd import joint_pd_component
    from modelgen.fmu.plant import plant_component
    from modelgen.fmu.robot_models import RobotModels
    from modelgen.spec.yaml_robot import FMU_VARIABLE_NAMES

    declared = set()
    for file in ("planar2.yaml", "planar2_motors.yaml", "rrp3.yaml"):
        robot = modelgen.load_robot(EXAMPLES / file)
        models = RobotModels.derive(robot)
        comps = [plant_component(models)]
        if robot.has_actuators:
            comps += [plant_component(models, voltage=True), joint_pd_component(models, numeric(models.model))]
        comps += [
            controller_component(models, law, s)
            for law in LAWS
            for s in (STRUCTURES if law == "robust_unmodeled" else ("eq27",))
        ]
        prefixes = tuple(f"{x}_" for x in [*(j.name for j in robot.joints), *(j.link_name for j in robot.joints)])
        for comp in comps:
            for v in comp.variables:
                base = v.name.split("[")[0]
                if base not in robot.parameters and not base.startswith(prefixes):
                    declared.add(base)
    assert declared <= FMU_VARIABLE_NAMES, sorted(declared - FMU_VARIABLE_NAMES)


@pytest.mark.parametrize("kind", ["fifo", "device", "directory"])
def test_a_robot_file_that_is_not_a_regular_file_is_refused_at_once(tmp_path, kind: str) -> None:
    """A FIFO would block the reader forever and /dev/zero never ends: refused before reading, in one line."""
    path = tmp_path / "robot.yaml"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "device":
        path.symlink_to("/dev/zero")
    else:
        path.mkdir()
    proc = subprocess.run(
        [sys.executable, "-m", "modelgen", "check", str(path)], capture_output=True, text=True, timeout=CLI_TIMEOUT
    )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert f"{path}: <file>: expected a regular file" in proc.stderr
