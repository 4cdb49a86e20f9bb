"""``teleop_operator_csv``: the operator's force F_h*(t) (Eq. 60) from a CSV table shipped in the FMU's resources.

The generator validates the table (one-line errors naming file and line) and ships it as
``resources/force_table.csv``; the FMU reads it from the resource location it is given (FMI 2: a file URI,
FMI 3: a directory path) when initialization mode is entered, checks it again by the same rules and
interpolates linearly (held outside the table).  Checked here: F_h* against numpy.interp, fmpy validate,
byte-identical regeneration, bad tables on the Python side and (edited or removed after the build) in the FMU,
resource locations with spaces and in the other URI forms, the host's decimal point, gcc and clang builds; the
reader's limits (MAX_FILE_BYTES, also for /dev/zero; the byte order mark outside the line length) and order of
checks against the generator's, its messages (the reason first, long paths cut to their end, bytes outside
printable ASCII escaped), and the manifest's hash of the table as validated.
"""

from __future__ import annotations

import ctypes
import json
import os
import shutil
import subprocess
import sys
import urllib.parse
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import fmi2
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import (
    FMU3Slave,
    fmi3InstanceEnvironment,
    fmi3IntermediateUpdateCallback,
    fmi3LogMessageCallback,
    fmi3ValueReference,
    printLogMessage,
)
from fmpy.model_description import read_model_description
from fmpy.validation import validate_fmu

from modelgen.cli import main
from modelgen.errors import TableError
from modelgen.fmu.build import CFLAGS, build_fmu
from modelgen.fmu.teleop import human_operator_component, teleop_components
from modelgen.package import default_operator_table
from modelgen.spec.force_table import (
    LINE_MAX,
    MAX_FILE_BYTES,
    force_table_from_rows,
    parse_force_table,
    read_force_table,
    read_table_bytes,
)

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

VERSIONS = (2, 3)
RESOURCE = "resources/force_table.csv"
MODEL = "teleop_operator_csv"


def _table_text() -> str:
    """An irregular table (first time 0.15 s, so the FMU starts before it) in a loose but valid layout."""
    rng = np.random.default_rng(11)
    times = np.round(np.sort(rng.uniform(0.15, 1.7, 23)), 6)
    times = np.unique(np.concatenate([[0.15], times, [1.7]]))
    forces = np.round(rng.uniform(-5.0, 5.0, times.size), 5)
    lines = [" time [s] ,\tforce [N]"]
    for k, (t, f) in enumerate(zip(times, forces, strict=True)):
        f_text = f"{f:.4e}" if k % 3 == 0 else repr(float(f))
        t_text = repr(float(t))
        lines.append(f"{t_text} , {f_text}" if k % 2 else f"{t_text},{f_text}")
        if k == 5:
            lines.append("   ")  # blank lines are skipped
    return "\r\n".join(lines) + "\r\n"


TABLE_TEXT = _table_text()
TABLE = parse_force_table(TABLE_TEXT.encode(), "table.csv")
T, F = np.array(TABLE.times), np.array(TABLE.forces)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """FMI 2 and 3 FMUs of TABLE_TEXT (from a file), with max_points = 40."""
    out = tmp_path_factory.mktemp("operator_csv")
    (out / "table.csv").write_text(TABLE_TEXT, newline="")
    comp = human_operator_component("csv", table=out / "table.csv", max_points=40)
    return {v: build_fmu(comp, v, out / f"fmi{v}" / f"{MODEL}.fmu") for v in VERSIONS}


class Op:
    """An fmpy instance of the operator FMU in ``unzipped``.  ``location``: the resource location handed to
    fmi2Instantiate / fmi3InstantiateCoSimulation (bytes or None for NULL); by default fmpy's own (a file URI
    of <unzipped>/resources for FMI 2, the directory path with a separator for FMI 3)."""

    DEFAULT = object()

    def __init__(self, unzipped: str | Path, location: object = DEFAULT):
        self.md = read_model_description(str(unzipped))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmi3 = self.md.fmiVersion == "3.0"
        kwargs = {"guid": self.md.guid, "unzipDirectory": str(unzipped), "modelIdentifier": MODEL}
        self.fmu = (FMU3Slave if self.fmi3 else FMU2Slave)(instanceName="op", **kwargs)
        if location is Op.DEFAULT:
            self.fmu.instantiate()
        elif self.fmi3:
            self.fmu.logMessage = fmi3LogMessageCallback(printLogMessage)
            self.fmu.intermediateUpdate = fmi3IntermediateUpdateCallback()
            self.fmu.component = self.fmu.fmi3InstantiateCoSimulation(
                b"op", self.md.guid.encode(), location, False, False, False, False,
                (fmi3ValueReference * 0)(), 0, fmi3InstanceEnvironment(), self.fmu.logMessage,
                self.fmu.intermediateUpdate,
            )  # fmt: skip
        else:
            self.fmu.callbacks = fmi2.defaultCallbacks
            self.fmu.component = self.fmu.fmi2Instantiate(
                b"op", fmi2.fmi2CoSimulation, self.md.guid.encode(), location, ctypes.byref(fmi2.defaultCallbacks),
                fmi2.fmi2False, fmi2.fmi2False,
            )  # fmt: skip
        assert self.fmu.component, "instantiation failed"
        self.t = 0.0

    def enter(self) -> None:
        if self.fmi3:
            self.fmu.enterInitializationMode(startTime=0.0)
        else:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()

    def start(self) -> Op:
        self.enter()
        self.fmu.exitInitializationMode()
        return self

    def set(self, values: dict[str, float]) -> None:
        refs = [self.vr[k] for k in values]
        (self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal)(refs, [float(x) for x in values.values()])

    def get(self, *names: str) -> np.ndarray:
        refs = [self.vr[k] for k in names]
        return np.array((self.fmu.getFloat64 if self.fmi3 else self.fmu.getReal)(refs))

    def step_to(self, t: float) -> None:
        if t > self.t:
            self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=t - self.t)
            self.t = t

    def close(self) -> None:
        try:
            self.fmu.terminate()
        except FMICallException:  # refused in Initialization Mode and after an error (FMI 2/3): free anyway
            pass
        self.fmu.freeInstance()


def _extract(fmu: Path, dest: Path) -> Path:
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(dest)
    return dest


def _rezip(fmu: Path, dest: Path, resource: bytes | None) -> Path:
    """A copy of ``fmu`` whose table resource is replaced by ``resource`` (``None``: left out)."""
    dest.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as out:
        for info in src.infolist():
            if info.filename != RESOURCE:
                out.writestr(info, src.read(info))
        if resource is not None:
            out.writestr(RESOURCE, resource)
    return dest


def _fails_to_initialize(op: Op, capsys) -> str:
    """Entering initialization fails with fmiError; return what the FMU logged."""
    with pytest.raises(FMICallException) as err:
        op.enter()
    assert err.value.status == 3
    with pytest.raises(FMICallException):  # in the error state: no way on to step mode
        op.fmu.exitInitializationMode()
    with pytest.raises(FMICallException):  # Terminate is refused after an error (FMI 2 and 3)
        op.fmu.terminate()
    op.fmu.freeInstance()
    return capsys.readouterr().out


def _error_line(log: str) -> str:
    """The message of the model (the first one logged; each is one line)."""
    lines = [line for line in log.splitlines() if line.startswith(f"[ERROR] {MODEL}")]
    assert lines, log
    return lines[0]


def _check_interpolation(op: Op, times) -> list[float]:
    rng = np.random.default_rng(5)
    human = {"M_h": 0.7, "B_h": 8.0, "K_h": 90.0}
    op.set(human)
    op.fmu.exitInitializationMode()
    stars = []
    for t in sorted(times):
        op.step_to(float(t))
        x, v, a = rng.uniform(-0.1, 0.1), rng.uniform(-1, 1), rng.uniform(-10, 10)
        op.set({"x_m": x, "v_m": v, "a_m": a})
        F_h, F_star = op.get("F_h", "F_h_star")
        want = float(np.interp(op.t, T, F))
        assert F_star == pytest.approx(want, rel=0, abs=1e-12), op.t
        assert F_h == pytest.approx(want - (human["M_h"] * a + human["B_h"] * v + human["K_h"] * x), abs=1e-12)
        stars.append(F_star)
    return stars


# ---------------------------------------------------------------------------------------------------------------
# the FMU against numpy.interp of the CSV


@pytest.mark.parametrize("version", VERSIONS)
def test_force_is_the_linear_interpolation_of_the_table(built, version, tmp_path):
    op = Op(_extract(built[version], tmp_path / "x"))
    op.enter()
    assert op.get("F_h_star")[0] == F[0]  # held before the first time (t = 0 < 0.15), in initialization mode
    rng = np.random.default_rng(2)
    times = {*np.round(rng.uniform(0.0, 2.3, 120), 7).tolist(), *T.tolist(), *(T[1:-1] + 1e-9).tolist()}
    stars = _check_interpolation(op, times)
    assert op.get("F_h_star")[0] == F[-1]  # held after the last time
    op.close()
    assert len(stars) > 150 and np.ptp(stars) > 5.0


@pytest.mark.parametrize("version", VERSIONS)
def test_fmpy_validate(built, version):
    assert validate_fmu(str(built[version])) == []
    md = read_model_description(str(built[version]))
    outputs = {u.variable.name: sorted(d.name for d in (u.dependencies or [])) for u in md.outputs}
    assert outputs == {"F_h": ["a_m", "v_m", "x_m"], "F_h_star": []}
    assert {v.name for v in md.modelVariables} == {"time", "M_h", "B_h", "K_h", "x_m", "v_m", "a_m", "F_h", "F_h_star"}


def test_the_resource_is_the_canonical_table(built):
    with zipfile.ZipFile(built[2]) as zf:
        shipped = zf.read(RESOURCE)
        model_c = zf.read("sources/model.c").decode()
    assert shipped == TABLE.csv()
    assert shipped.startswith(b"time,force\n") and b"\r" not in shipped
    again = parse_force_table(shipped, "shipped")
    assert again.times == TABLE.times and again.forces == TABLE.forces  # repr round-trips exactly
    assert "#define NT 40 " in model_c  # the capacity is max_points


def test_generation_is_byte_identical_and_independent_of_the_layout(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    (tmp_path / "a" / "t.csv").write_text(TABLE_TEXT, newline="")
    tidy = "\n".join(f"{t},{f}" for t, f in zip(TABLE.times, TABLE.forces, strict=True)) + "\n"  # no header, LF
    (tmp_path / "b" / "t.csv").write_text(tidy)
    for version in VERSIONS:
        paths = [
            build_fmu(human_operator_component("csv", table=tmp_path / d / "t.csv"), version, tmp_path / f"{d}{k}.fmu")
            for k, d in enumerate("aab")
        ]
        data = [p.read_bytes() for p in paths]
        assert data[0] == data[1] == data[2]
    other = human_operator_component("csv", table=[(0.0, 0.0), (1.0, 2.0)])
    token = read_model_description(str(build_fmu(other, 3, tmp_path / "o.fmu"))).guid
    assert token != read_model_description(str(tmp_path / "a0.fmu")).guid  # the GUID hashes the resource


def test_rows_give_the_same_table_as_the_file(tmp_path):
    rows = list(zip(TABLE.times, TABLE.forces, strict=True))
    comp = human_operator_component("csv", table=rows, max_points=40)
    assert comp.resources["force_table.csv"] == TABLE.csv()
    assert comp.source == "human_operator_component('csv', table='<rows>', max_points=40)"
    assert force_table_from_rows(np.array(rows)).times == TABLE.times  # numpy rows too
    comp = human_operator_component("csv", table=TABLE, max_points=40)  # an already validated table
    assert comp.resources["force_table.csv"] == TABLE.csv()
    assert comp.source == "human_operator_component('csv', table='table.csv', max_points=40)"
    with pytest.raises(ValueError, match="more than max_points=10"):
        human_operator_component("csv", table=TABLE, max_points=10)


def test_default_table_is_push_hold_release():
    table = read_force_table(default_operator_table())
    forces = np.array(table.forces)
    assert forces[0] == 0.0 and forces[-1] == 0.0 and forces.max() > 0.0
    held = np.flatnonzero(forces == forces.max())
    assert held.size >= 2 and table.times[held[-1]] > table.times[held[0]]  # a hold phase
    comps = {c.model_identifier: c for c in teleop_components()}
    assert comps[MODEL].resources["force_table.csv"] == table.csv()
    assert comps[MODEL].stop_time > table.times[-1]


# ---------------------------------------------------------------------------------------------------------------
# bad tables: one-line errors naming file and line, in Python and (same rules) in the FMU

BAD = [  # (name, content, field of the error, words of its expectation)
    ("not_increasing", b"time,force\n0,0\n1,1\n1,2\n", "line 4, time", "strictly increasing"),
    ("decreasing", b"0,0\n1,1\n0.5,2\n", "line 3, time", "strictly increasing"),
    ("nan_force", b"0,0\n1,nan\n", "line 2, force", "finite"),
    ("infinite_time", b"0,0\n-inf,1\n", "line 2, time", "finite"),
    ("overflow", b"0,0\n1,1e999\n", "line 2, force", "finite"),
    ("nan_in_line_1_is_no_header", b"NaN,0\n1,1\n", "line 1, time", "finite"),
    ("one_point", b"time,force\n0,1\n", "<table>", "at least 2 points"),
    ("empty", b"", "<table>", "at least 2 points"),
    ("non_numeric", b"0,0\n1,abc\n", "line 2, force", "decimal number"),
    ("empty_field", b"0,0\n1,\n", "line 2, force", "decimal number"),
    ("hex", b"0,0\n0x10,1\n", "line 2, time", "decimal number"),
    ("three_columns", b"time,force\n0,0,0\n1,1\n", "line 2", "2 comma-separated columns"),
    ("one_column", b"0\n1\n", "line 1", "2 comma-separated columns"),
    ("semicolons", b"0;0\n1;1\n", "line 1", "2 comma-separated columns"),
    ("second_header", b"t,F\n0,0\nt,F\n1,1\n", "line 3, time", "decimal number"),
    ("nul_byte", b"0,0\n1\x00,1\n", "line 2", "NUL"),
    ("long_line", b"0,0\n1," + b"0" * LINE_MAX + b"\n", "line 2", f"at most {LINE_MAX} characters"),
]


@pytest.mark.parametrize("name,content,field,words", BAD, ids=[b[0] for b in BAD])
def test_bad_table_is_a_one_line_error(tmp_path, name, content, field, words):
    path = tmp_path / f"{name}.csv"
    path.write_bytes(content)
    with pytest.raises(TableError) as err:
        human_operator_component("csv", table=path)
    message = str(err.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: {field}: expected "), message
    assert words in message, message


def test_too_many_points_names_the_first_line_beyond_max_points(tmp_path):
    path = tmp_path / "long.csv"
    path.write_text("time,force\n" + "".join(f"{k},{k % 2}\n" for k in range(5)))
    human_operator_component("csv", table=path, max_points=5)
    with pytest.raises(TableError, match=r"long\.csv: line 5: expected at most 3 points \(max_points\), got more"):
        human_operator_component("csv", table=path, max_points=3)
    with pytest.raises(TableError, match=r"<rows>: rows\[3\]: expected at most 3 points"):
        human_operator_component("csv", table=[(k, 0) for k in range(5)], max_points=3)


def test_missing_file_and_bad_arguments(tmp_path):
    with pytest.raises(TableError, match=r"nope\.csv: <file>: expected a readable CSV file, got No such file"):
        human_operator_component("csv", table=tmp_path / "nope.csv")
    with pytest.raises(TableError, match="<file>: expected a readable CSV file"):
        human_operator_component("csv", table=tmp_path)  # a directory
    for rows, field in [
        ([(0, 0), (0, 1)], r"rows\[1\], time: expected a time greater"),
        ([(0, 0), (1, float("nan"))], r"rows\[1\], force: expected a finite number in N"),
        ([(0, 0), (True, 1)], r"rows\[1\], time: expected a finite number"),
        ([(0, 0), (1, 2, 3)], r"rows\[1\]: expected a pair"),
        ([(0, 0), "1,2"], r"rows\[1\]: expected a pair"),
        ([(0, 0)], r"<rows>: rows: expected at least 2 points"),
        (5, r"<rows>: rows: expected a sequence"),
    ]:
        with pytest.raises(TableError, match=field):
            human_operator_component("csv", table=rows)
    for max_points in (1, 0, 2.5, True, 100_001):
        with pytest.raises(ValueError, match="max_points"):
            human_operator_component("csv", max_points=max_points)
    with pytest.raises(ValueError, match="profile='csv' only"):
        human_operator_component("table", table=[(0, 0), (1, 1)])
    with pytest.raises(ValueError, match="profile='csv' only"):
        human_operator_component("step", max_points=10)


def test_cli_operator_table(tmp_path, capsys):
    for name, content, field, _words in BAD:
        path = tmp_path / f"{name}.csv"
        path.write_bytes(content)
        out = tmp_path / f"out_{name}"
        assert main(["generate-teleop", "--out", str(out), "--fmi", "3", "--quiet", "--operator-table", str(path)]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"modelgen: error: {path}: {field}: expected ") and err.count("\n") == 1, err
        assert not out.exists()  # nothing written
    path = tmp_path / "mine.csv"
    path.write_text("t,F\n0,0\n0.5,3\n1,0\n")
    out = tmp_path / "teleop"
    assert main(["generate-teleop", "--out", str(out), "--fmi", "3", "--quiet", "--operator-table", str(path)]) == 0
    with zipfile.ZipFile(out / "fmi3" / f"{MODEL}.fmu") as zf:
        assert zf.read(RESOURCE) == b"time,force\n0.0,0.0\n0.5,3.0\n1.0,0.0\n"
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["operator_table"]["path"] == "mine.csv"
    assert f"fmi3/{MODEL}.fmu" in manifest["outputs"] and "fmi3/teleop_master.fmu" in manifest["outputs"]


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("name,content,field,words", BAD, ids=[b[0] for b in BAD])
def test_bad_resource_fails_initialization_with_a_logged_error(built, version, tmp_path, capsys, name, content,
                                                               field, words):  # fmt: skip
    """The same bad tables written into the FMU after the build: the FMU's own checks name the same line (the
    reason first, the file last)."""
    fmu = _rezip(built[version], tmp_path / f"{name}.fmu", content)
    log = _fails_to_initialize(Op(_extract(fmu, tmp_path / "x")), capsys)
    line = _error_line(log)
    assert line.startswith(f"[ERROR] {MODEL}: force table {field}: expected "), log
    assert line.endswith(f"(file {tmp_path}/x/resources/force_table.csv)"), log
    assert words.split()[-1] in line, log


@pytest.mark.parametrize("version", VERSIONS)
def test_more_points_than_the_capacity_fail_initialization(built, version, tmp_path, capsys):
    rows = [f"{k * 0.01!r},{k % 3}\n" for k in range(41)]
    fmu = _rezip(built[version], tmp_path / "big.fmu", "".join(rows).encode())
    log = _fails_to_initialize(Op(_extract(fmu, tmp_path / "x")), capsys)
    assert "line 41: expected at most 40 points (the capacity fixed at generation, max_points)" in log, log
    fmu = _rezip(built[version], tmp_path / "full.fmu", "".join(rows[:40]).encode())  # 40 points: fine
    op = Op(_extract(fmu, tmp_path / "y")).start()
    op.step_to(0.395)
    assert op.get("F_h_star")[0] == pytest.approx(np.interp(0.395, np.arange(40) * 0.01, np.arange(40) % 3))
    op.close()


@pytest.mark.parametrize("version", VERSIONS)
def test_removed_or_garbage_resource_fails_initialization(built, version, tmp_path, capsys):
    fmu = _rezip(built[version], tmp_path / "none.fmu", None)
    log = _fails_to_initialize(Op(_extract(fmu, tmp_path / "x")), capsys)
    line = _error_line(log)
    assert line.startswith(f"[ERROR] {MODEL}: force table <file>: expected a readable CSV file, got No such file")
    assert line.endswith("/x/resources/force_table.csv)"), log
    garbage = bytes(np.random.default_rng(0).integers(0, 256, 3000, dtype=np.uint8))
    fmu = _rezip(built[version], tmp_path / "garbage.fmu", garbage)
    log = _fails_to_initialize(Op(_extract(fmu, tmp_path / "y")), capsys)
    assert f"[ERROR] {MODEL}: force table line " in log, log


@pytest.mark.parametrize("version", VERSIONS)
def test_an_edited_resource_is_read_by_the_same_rules(built, version, tmp_path):
    """Any layout the generator accepts, the FMU accepts: BOM, header, CR LF, blanks, tabs, .5 / 5. / 1e-1."""
    text = b"\xef\xbb\xbftime;comment,force\r\n\r\n 0.1 ,\t.5\r\n2e-1,5.\r\n\t\r\n+0.35,-1.25E+0\r\n1,1e-1"
    table = parse_force_table(text, "edited")
    assert table.times == (0.1, 0.2, 0.35, 1.0) and table.forces == (0.5, 5.0, -1.25, 0.1)
    op = Op(_extract(_rezip(built[version], tmp_path / "e.fmu", text), tmp_path / "x")).start()
    for t in (0.0, 0.1, 0.15, 0.2, 0.3, 0.35, 0.6, 1.0, 1.5):
        op.step_to(t)
        assert op.get("F_h_star")[0] == pytest.approx(np.interp(t, table.times, table.forces), rel=0, abs=1e-14)
    op.close()


# ---------------------------------------------------------------------------------------------------------------
# the resource location


@pytest.mark.parametrize("version", VERSIONS)
def test_resource_path_with_spaces_and_escapes(built, version, tmp_path):
    unzipped = _extract(built[version], tmp_path / "with space" / "a b%20c é")
    if version == 2:
        uri = Path(unzipped, "resources").as_uri()
        assert "with%20space/a%20b%2520c%20%C3%A9/resources" in uri  # what fmpy hands the FMU
    op = Op(unzipped)
    op.enter()
    _check_interpolation(op, np.linspace(0.0, 2.0, 41))
    op.close()


def _works(op: Op) -> None:
    op.start()
    op.step_to(T[3])
    assert op.get("F_h_star")[0] == F[3]
    op.close()


def test_fmi2_resource_uri_forms(built, tmp_path, capsys):
    unzipped = _extract(built[2], tmp_path / "dir with space")
    quoted = urllib.parse.quote(str(unzipped / "resources"))
    for uri in (
        f"file:{quoted}",
        f"file://localhost{quoted}",
        f"FILE://LOCALHOST{quoted}/",
        f"file://{quoted}".replace("resources", "%72esources"),  # an escaped letter
    ):
        _works(Op(unzipped, uri.encode()))
    for uri, why in (
        (None, "no resource location was given"),
        (b"", "no resource location was given"),
        (f"http://example.org{quoted}".encode(), "it is not a file: URI"),
        (f"file://server{quoted}".encode(), "host"),
        (b"file:relative/resources", "no absolute path"),
        (f"file://{quoted}%2".encode(), "'%' not followed by two hexadecimal digits"),
        (f"file://{quoted}%00".encode(), "NUL"),
        (f"file://{quoted}/elsewhere".encode(), "No such file"),
        (("file://" + "/x" * 2100).encode(), "too long"),
    ):
        log = _fails_to_initialize(Op(unzipped, uri), capsys)
        assert f"[ERROR] {MODEL}" in log or "[ERROR] cannot locate resource file 'force_table.csv'" in log, log
        assert why in log, (uri, log)


def test_fmi3_resource_path_forms(built, tmp_path, capsys):
    unzipped = _extract(built[3], tmp_path / "dir with space")
    _works(Op(unzipped, str(unzipped / "resources").encode()))  # no trailing separator: one is added
    _works(Op(unzipped, (str(unzipped / "resources") + "/").encode()))
    for path, why in ((None, "no resource location was given"), (b"/nonexistent/", "No such file")):
        log = _fails_to_initialize(Op(unzipped, path), capsys)
        assert why in log, log


@pytest.mark.parametrize("version", VERSIONS)
def test_reset_reads_the_table_again(built, version, tmp_path):
    op = Op(_extract(built[version], tmp_path / "x")).start()
    op.step_to(1.0)
    op.fmu.reset()  # ModelData back to its defaults: the table is gone until the next initialization
    op.t = 0.0
    op.enter()
    assert op.get("F_h_star")[0] == F[0]
    op.fmu.exitInitializationMode()
    op.step_to(T[7])
    assert op.get("F_h_star")[0] == F[7]
    op.close()


_LOCALE_SCRIPT = r"""
import json, locale, sys
sys.path.insert(0, sys.argv[3])
from test_operator_csv import Op
locale.setlocale(locale.LC_NUMERIC, "de_DE.UTF-8")
assert locale.localeconv()["decimal_point"] == ","
op = Op(sys.argv[1]).start()
values = []
for t in json.loads(sys.argv[2]):
    op.step_to(t)
    values.append(float(op.get("F_h_star")[0]))
op.close()
print(json.dumps(values))
"""


def test_the_hosts_decimal_point_does_not_matter(built, tmp_path):
    """A host running with LC_NUMERIC=de_DE (decimal comma) must read "0.5" as 0.5 all the same."""
    if shutil.which("localedef") is None:
        pytest.skip("needs localedef")
    locales = tmp_path / "locales"
    locales.mkdir()
    proc = subprocess.run(
        ["localedef", "-i", "de_DE", "-f", "UTF-8", str(locales / "de_DE.UTF-8")], capture_output=True, text=True
    )
    if not (locales / "de_DE.UTF-8").exists():
        pytest.skip(f"cannot build the de_DE locale: {proc.stderr.strip()}")
    times = [0.0, 0.2, 0.55, 1.0, 1.33, 2.0]
    for version in VERSIONS:
        unzipped = _extract(built[version], tmp_path / f"x{version}")
        run = subprocess.run(
            [sys.executable, "-c", _LOCALE_SCRIPT, str(unzipped), json.dumps(times), str(Path(__file__).parent)],
            capture_output=True,
            text=True,
            env={**os.environ, "LOCPATH": str(locales)},
        )
        assert run.returncode == 0, run.stderr
        np.testing.assert_allclose(json.loads(run.stdout), np.interp(times, T, F), rtol=0, atol=1e-12)


# ---------------------------------------------------------------------------------------------------------------
# the shipped sources


@pytest.mark.parametrize("compiler", ["gcc", "clang"])
def test_sources_compile_standalone(built, compiler, tmp_path):
    if shutil.which(compiler) is None:
        pytest.skip(f"needs {compiler}")
    for version in VERSIONS:
        src = _extract(built[version], tmp_path / f"x{version}") / "sources"
        c_files = sorted(p.name for p in src.glob("*.c"))
        cmd = [compiler, *CFLAGS, "-Wshadow", "-Wconversion", "-shared", "-I.", *c_files, "-o", "x.so", "-lm"]
        proc = subprocess.run(cmd, cwd=src, capture_output=True, text=True)
        assert proc.returncode == 0, f"{compiler} FMI {version}: {proc.stderr}"
        model_c = (src / "model.c").read_text()
        assert "malloc" not in model_c and "calloc" not in model_c


# ---------------------------------------------------------------------------------------------------------------
# the reader's limits and its messages: reason first, paths cut to their end, bytes escaped, the generator's order


def _unzipped_with(fmu: Path, dest: Path, content: bytes | None) -> Path:
    """``fmu`` extracted into ``dest`` with ``content`` as its table (``None``: left as shipped)."""
    _extract(fmu, dest)
    if content is not None:
        (dest / RESOURCE).write_bytes(content)
    return dest


def _location(version: int, directory: bytes) -> bytes:
    """The resource location of ``directory`` (bytes) as handed to the FMU: a file URI (FMI 2) or the path."""
    return b"file://" + urllib.parse.quote_from_bytes(directory).encode() if version == 2 else directory


def _deep_directory(root: Path, length: int) -> Path:
    """A directory below ``root`` whose absolute path has ``length`` bytes."""
    path = str(root)
    while len(path) < length:
        path += "/" + "d" * min(200, length - len(path) - 1)
    assert len(path) == length
    os.makedirs(path)
    return Path(path)


@pytest.mark.parametrize("version", VERSIONS)
def test_a_long_resource_path_does_not_hide_the_reason(built, version, tmp_path, capsys):
    """Paths up to FMU_PATH_MAX (4096 with the NUL) against a log buffer of 512: the reason comes first and only
    the end of the path is shown (after "..."), so the message is whole and says what is wrong."""
    unzipped = _extract(built[version], tmp_path / "x")
    deep = _deep_directory(tmp_path / "deep", 4079)  # + "/force_table.csv": 4095 bytes, the longest path
    (deep / "force_table.csv").write_bytes(b"0,0\n1,nan\n")
    line = _error_line(_fails_to_initialize(Op(unzipped, _location(version, bytes(deep))), capsys))
    assert line.startswith(f"[ERROR] {MODEL}: force table line 2, force: expected a finite decimal number"), line
    tail = line[line.index("(file ...") + len("(file ...") : -1]
    assert 150 < len(tail) < 210 and str(deep / "force_table.csv").endswith(tail), line
    assert line.endswith("dddd/force_table.csv)") and len(line) < 511, line
    deeper = _deep_directory(tmp_path / "deeper", 4080)  # one byte more: the path does not fit
    line = _fails_to_initialize(Op(unzipped, _location(version, bytes(deeper))), capsys).splitlines()[0]
    assert line.startswith("[ERROR] cannot locate resource file 'force_table.csv': its path is too long"), line
    assert "(resource location '..." in line and line.endswith("dddd')") and len(line) < 511, line


@pytest.mark.parametrize("version", VERSIONS)
def test_logged_paths_and_excerpts_are_escaped_on_one_line(built, version, tmp_path, capsys):
    """A resource directory with LF, ESC and 0xFF in its name (URI: %0A, %1B, %FF) and a field with ESC in the
    table: one line each, every byte outside printable ASCII written \\xNN."""
    unzipped = _extract(built[version], tmp_path / "x")
    odd = os.fsencode(tmp_path) + b"/a\nb\x1bc\xffd"
    os.mkdir(odd)
    with open(odd + b"/force_table.csv", "wb") as f:
        f.write(b"0,0\n1,\x1b[31mX\n")
    if version == 2:
        assert b"/a%0Ab%1Bc%FFd" in _location(version, odd)
    log = _fails_to_initialize(Op(unzipped, _location(version, odd)), capsys)
    line = _error_line(log)
    assert line == (
        f"[ERROR] {MODEL}: force table line 2, force: expected a finite decimal number (a force in N), got "
        rf"'\x1b[31mX' (file {tmp_path}/a\x0ab\x1bc\xffd/force_table.csv)"
    ), log
    # + the state errors of the refused ExitInitializationMode and Terminate
    assert all(c.isprintable() for c in log.replace("\n", "")) and log.count("\n") == 3, log
    log = _fails_to_initialize(Op(unzipped, _location(version, odd + b"/no\nsuch")), capsys)
    line = _error_line(log)
    assert "expected a readable CSV file, got No such file" in line and r"c\xffd/no\x0asuch/force_table.csv)" in line
    assert log.count("\n") == 3, log


@pytest.mark.parametrize("version", VERSIONS)
def test_a_directory_as_the_table_says_why(built, version, tmp_path, capsys):
    unzipped = _extract(built[version], tmp_path / "x")
    (unzipped / RESOURCE).unlink()
    (unzipped / RESOURCE).mkdir()
    line = _error_line(_fails_to_initialize(Op(unzipped), capsys))
    assert line.startswith(f"[ERROR] {MODEL}: force table <file>: expected a readable CSV file, got Is a directory")
    with pytest.raises(TableError, match=r"force_table\.csv: <file>: expected a readable CSV file, got Is a dir"):
        read_force_table(unzipped / RESOURCE)


# (name, content): the generator and the FMU accept or reject each alike, naming the same line
EDGES = [
    ("bom_512", b"\xef\xbb\xbf0," + b"0" * 510 + b"\n1,1\n"),  # the byte order mark is not part of the line
    ("bom_513", b"\xef\xbb\xbf0," + b"0" * 511 + b"\n1,1\n"),
    ("bom_512_crlf", b"\xef\xbb\xbf0," + b"0" * 510 + b"\r\n1,1\r\n"),
    ("bom_only_line", b"\xef\xbb\xbf\r\n0,0\n1,1\n"),
    ("bom_header", b"\xef\xbb\xbftime,force\n0,0\n1,1\n"),
    ("bom_not_first", b"0,0\n\xef\xbb\xbf1,1\n"),
    ("len_512", b"0,0\n1," + b"0" * 510 + b"\n"),
    ("len_512_cr", b"0,0\n1," + b"0" * 510 + b"\r\n"),
    ("len_513", b"0,0\n1," + b"0" * 511 + b"\n"),
    ("len_512_two_cr", b"0,0\n1," + b"0" * 510 + b"\r\r\n"),
    ("long_1e5", b"0,0\n1," + b"1" * 100_000 + b"\n"),
    ("nul_after_512", b"0,0\n1," + b"0" * 600 + b"\x00\n"),  # NUL before length, as in Python
    ("cr_only", b"time,force\r0,0\r1,1\r"),
    ("no_final_newline", b"0,0\n1,1"),
    ("tiny_value", b"0,0\n1,1e-400\n"),
    ("control_in_field", b"0,0\n1,\x1b[31mX\n"),
    ("latin1_junk", b"0,0\n\xff\xfe,1\n"),
    ("utf8_header", "temps,força\n0,0\n1,1\n".encode()),
    ("vertical_tab", b"0,0\n1,\x0b1\n"),
    ("trailing_junk", b"0,0\n1,0.5x\n"),  # rejected by the tokenizer: strtod never sees it
]


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("name,content", EDGES, ids=[e[0] for e in EDGES])
def test_the_fmu_and_the_generator_agree_on_edge_cases(built, version, tmp_path, capsys, name, content):
    try:
        table = parse_force_table(content, name)
    except TableError as err:
        table, field, got = None, err.field, err.got
    op = Op(_unzipped_with(built[version], tmp_path / "x", content))
    if table is None:
        line = _error_line(_fails_to_initialize(op, capsys))
        assert line.startswith(f"[ERROR] {MODEL}: force table {field}: expected "), (line, field)
        if "characters" in line:
            assert line.split(" (file ")[0].endswith(f"got {got}"), (line, got)
    else:
        op.start()
        op.step_to(table.times[-1])
        assert op.get("F_h_star")[0] == table.forces[-1]
        op.close()


def test_bom_512_is_accepted_by_the_fmu(built, tmp_path):
    """The reviewer's case: a BOM and a line of 512 characters is a valid table (the BOM does not count)."""
    op = Op(_unzipped_with(built[2], tmp_path / "x", EDGES[0][1])).start()
    op.step_to(1.0)
    assert op.get("F_h_star")[0] == 1.0
    op.close()


@pytest.mark.parametrize("version", VERSIONS)
def test_the_fmu_reads_at_most_max_file_bytes(built, version, tmp_path, capsys):
    """A table of more than MAX_FILE_BYTES bytes (valid lines followed by blank ones) is rejected by both, before
    its lines; one of exactly MAX_FILE_BYTES is fine; /dev/zero (endless, no size) ends with the same error."""
    head = b"0,0\n1,1\n"
    exact = head + b"\n" * (MAX_FILE_BYTES - len(head))
    big = exact + b"\n"
    broken = b"0,0\nx,1\n" + b"\n" * MAX_FILE_BYTES  # a bad line as well: the size is what is reported
    expected = f"[ERROR] {MODEL}: force table <file>: expected at most {MAX_FILE_BYTES} bytes, got more (file "
    for k, content in enumerate((big, broken)):
        (tmp_path / "t.csv").write_bytes(content)
        with pytest.raises(TableError, match=f"t.csv: <file>: expected at most {MAX_FILE_BYTES} bytes, got more"):
            read_force_table(tmp_path / "t.csv")
        op = Op(_unzipped_with(built[version], tmp_path / f"x{k}", content))
        assert _error_line(_fails_to_initialize(op, capsys)).startswith(expected)
    op = Op(_unzipped_with(built[version], tmp_path / "y", exact)).start()
    op.step_to(1.0)
    assert op.get("F_h_star")[0] == 1.0
    op.close()
    unzipped = _extract(built[version], tmp_path / "z")
    (unzipped / RESOURCE).unlink()
    (unzipped / RESOURCE).symlink_to("/dev/zero")
    assert _error_line(_fails_to_initialize(Op(unzipped), capsys)).startswith(expected)


def test_read_limit_is_that_of_the_read(tmp_path, monkeypatch):
    """The size is not looked up before reading: a file that grew after its size was taken (here: stat says 0)
    is cut off at MAX_FILE_BYTES + 1 bytes all the same."""
    path = tmp_path / "grown.csv"
    path.write_bytes(b"0,0\n1,1\n" + b"\n" * MAX_FILE_BYTES)
    real_stat = Path.stat
    monkeypatch.setattr(Path, "stat", lambda self, **kw: os.stat_result((0,) * 10) if self == path else real_stat(self))
    assert path.stat().st_size == 0
    with pytest.raises(TableError, match=f"grown.csv: <file>: expected at most {MAX_FILE_BYTES} bytes, got more"):
        read_force_table(path)
    with pytest.raises(TableError, match=f"grown.csv: <file>: expected at most {MAX_FILE_BYTES} bytes"):
        read_table_bytes(path)


def test_the_manifest_hashes_the_validated_bytes(tmp_path, monkeypatch):
    """generate-teleop reads the table once: the manifest's operator_table.sha256 is that of the bytes validated
    (the input as read), even if the file is removed right after (before: a second read, a traceback)."""
    import hashlib

    import modelgen.generate as generate

    path = tmp_path / "mine.csv"
    data = b"t,F\r\n0,0\r\n0.5,3\r\n1,0\r\n"
    path.write_bytes(data)
    original = generate.teleop_components

    def then_remove(table):
        comps = original(table)
        path.unlink()  # gone after validation, before the manifest is written
        return comps

    monkeypatch.setattr(generate, "teleop_components", then_remove)
    manifest = generate.generate_teleop(tmp_path / "out", fmi="3", operator_table=path)
    assert manifest["operator_table"] == {"path": "mine.csv", "sha256": hashlib.sha256(data).hexdigest()}
    with zipfile.ZipFile(tmp_path / "out" / "fmi3" / f"{MODEL}.fmu") as zf:
        assert zf.read(RESOURCE) == parse_force_table(data).csv()  # what was validated is what is shipped
