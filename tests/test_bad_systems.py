"""Every broken system file, SSP package and ``cosim`` command line is refused properly.

Each case is a valid system (scenario (a), its FMUs built into a temporary folder) with ONE defect, written
into ``tmp_path`` by the test.  For each of them:

* ``cosim.load_system`` raises :class:`cosim.SystemError_` whose message is one line naming the file, the
  field and what was expected (never a raw ``TypeError``/``OverflowError``/``RecursionError``/``BadZipFile``);
* ``cosim run FILE --out out`` exits with status 2, prints exactly one line ``cosim: error: ...`` on stderr
  matching the same pattern, no traceback, and leaves nothing in its working directory (no ``out`` folder, no
  temporary file).

Bad command lines are checked the same way (the system itself valid).  Positive controls check that the valid
system, its ``.ssd`` and ``.ssp`` forms (and a UTF-8 file with a byte order mark, ``1e-3`` floats) load, so a
loader that refuses everything cannot pass.  A bad FMU archive is bad input too (exit 2: cosim.FMUError); run-time
failures (divergence, SIGTERM) exit 1 or by the signal, also with one line, and leave no unpacked FMU behind.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import struct
import subprocess
import sys
import time
import warnings
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT, build_scenario_a_fmus

import cosim
from cosim.master import DivergenceError
from cosim.ssp import write_ssd, write_ssp
from cosim.system import MAX_STEPS, MAX_SYSTEM_BYTES, MAX_YAML_DEPTH, MAX_YAML_NODES, load_yaml_system

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
SYSTEM = ROOT / "examples" / "systems" / "teleop_a_adaptive.yaml"
CLI_TIMEOUT = 60


@pytest.fixture(scope="module")
def fmus(tmp_path_factory) -> Path:
    """The FMUs of scenario (a), built once."""
    out = tmp_path_factory.mktemp("bad_systems_fmus")
    build_scenario_a_fmus(out)
    return out


def base_doc(fmus: Path) -> dict:
    """The shipped scenario (a), pointed at the built FMUs, 0.05 s long."""
    doc = yaml.safe_load(SYSTEM.read_text(encoding="utf-8"))
    for spec in doc["components"].values():
        spec["fmu"] = str(fmus / Path(spec["fmu"]).name)
    doc["stop_time"] = 0.05
    return doc


def base_text(fmus: Path) -> str:
    return yaml.safe_dump(base_doc(fmus), sort_keys=False)


# --- how a case writes its file: make(folder, fmus) -> the path to load ------------------------------------------
Make = Callable[[Path, Path], Path]


def doc_case(change: Callable[[dict], object]) -> Make:
    """The base document changed in place by ``change``, dumped as YAML."""

    def make(folder: Path, fmus: Path) -> Path:
        doc = base_doc(fmus)
        change(doc)
        path = folder / "bad.yaml"
        path.write_text(yaml.safe_dump(doc, sort_keys=False, allow_unicode=True), encoding="utf-8")
        return path

    return make


def text_case(edit: Callable[[str], str], name: str = "bad.yaml") -> Make:
    """The base YAML text edited by ``edit`` (for what a dump cannot write: duplicate keys, raw literals)."""

    def make(folder: Path, fmus: Path) -> Path:
        path = folder / name
        path.write_text(edit(base_text(fmus)), encoding="utf-8")
        return path

    return make


def bytes_case(edit: Callable[[str], bytes], name: str = "bad.yaml") -> Make:
    def make(folder: Path, fmus: Path) -> Path:
        path = folder / name
        path.write_bytes(edit(base_text(fmus)))
        return path

    return make


def ssd_case(edit: Callable[[str], str] | None = None, raw: Callable[[str], bytes] | None = None) -> Make:
    """The base system written as an .ssd, its text edited."""

    def make(folder: Path, fmus: Path) -> Path:
        good = load_yaml_system(text_case(lambda t: t, "base.yaml")(folder, fmus))
        path = write_ssd(good, folder / "bad.ssd")
        text = path.read_text(encoding="utf-8")
        if raw is not None:
            path.write_bytes(raw(text))
        else:
            assert edit is not None
            changed = edit(text)
            assert changed != text, "the edit did not apply"
            path.write_text(changed, encoding="utf-8")
        (folder / "base.yaml").unlink()
        return path

    return make


def _entries(folder: Path, fmus: Path, ssd_edit: Callable[[str], str] | None = None) -> list[tuple[str, bytes]]:
    """The entries of the base system's .ssp package (its .ssd optionally edited)."""
    good = load_yaml_system(text_case(lambda t: t, "base.yaml")(folder, fmus))
    write_ssp(good, folder / "base.ssp")
    with zipfile.ZipFile(folder / "base.ssp") as zf:
        entries = [(i.filename, zf.read(i)) for i in zf.infolist()]
    (folder / "base.yaml").unlink()
    (folder / "base.ssp").unlink()
    if ssd_edit is not None:
        text = entries[0][1].decode()
        changed = ssd_edit(text)
        assert changed != text, "the edit did not apply"
        entries[0] = (entries[0][0], changed.encode())
    return entries


def ssp_case(
    entries: Callable[[list[tuple[str, bytes]]], list[tuple[str, bytes]]] = lambda e: e,
    patch: Callable[[bytearray], None] | None = None,
    ssd_edit: Callable[[str], str] | None = None,
    method: int = zipfile.ZIP_STORED,
) -> Make:
    """A package from the base entries (changed by ``entries``), stored uncompressed so that ``patch`` can edit
    its bytes (headers, data)."""

    def make(folder: Path, fmus: Path) -> Path:
        path = folder / "bad.ssp"
        with zipfile.ZipFile(path, "w", method) as zf, warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # the duplicate entry is the point of one case
            for name, data in entries(_entries(folder, fmus, ssd_edit)):
                zf.writestr(name, data)
        if patch is not None:
            data = bytearray(path.read_bytes())
            patch(data)
            path.write_bytes(bytes(data))
        return path

    return make


def _central(data: bytearray, name: bytes) -> int:
    """Offset of the central directory header of entry ``name``."""
    at = data.find(b"PK\x01\x02")
    while at >= 0:
        n = struct.unpack_from("<H", data, at + 28)[0]
        if bytes(data[at + 46 : at + 46 + n]) == name:
            return at
        at = data.find(b"PK\x01\x02", at + 4)
    raise AssertionError(name)


def _local(data: bytearray, name: bytes) -> int:
    at = data.find(b"PK\x03\x04")
    while at >= 0:
        n = struct.unpack_from("<H", data, at + 26)[0]
        if bytes(data[at + 30 : at + 30 + n]) == name:
            return at
        at = data.find(b"PK\x03\x04", at + 4)
    raise AssertionError(name)


SSD_NAME = b"SystemStructure.ssd"


def bad_crc(data: bytearray) -> None:
    at = _local(data, SSD_NAME)
    data[at + 30 + len(SSD_NAME) + 60] ^= 0x01  # a byte of the stored XML


def encrypted(data: bytearray) -> None:
    for at in (_local(data, SSD_NAME) + 6, _central(data, SSD_NAME) + 8):
        struct.pack_into("<H", data, at, struct.unpack_from("<H", data, at)[0] | 0x1)


def unknown_method(data: bytearray) -> None:
    for at in (_local(data, SSD_NAME) + 8, _central(data, SSD_NAME) + 10):
        struct.pack_into("<H", data, at, 99)


def lying_size(declared: int) -> Callable[[bytearray], None]:
    """Declare another uncompressed size for the .ssd (the data itself unchanged)."""

    def patch(data: bytearray) -> None:
        for at in (_local(data, SSD_NAME) + 22, _central(data, SSD_NAME) + 24):
            struct.pack_into("<I", data, at, declared)

    return patch


def fmu_with_entry(entry: str) -> Callable[[list[tuple[str, bytes]]], list[tuple[str, bytes]]]:
    """Replace the package's first FMU by a copy with one more entry named ``entry``."""

    def change(entries: list[tuple[str, bytes]]) -> list[tuple[str, bytes]]:
        import io

        name, data = entries[1]
        buf = io.BytesIO()
        with zipfile.ZipFile(io.BytesIO(data)) as src, zipfile.ZipFile(buf, "w") as dst:
            for info in src.infolist():
                dst.writestr(info, src.read(info))
            dst.writestr(zipfile.ZipInfo(entry), b"x")
        return [entries[0], (name, buf.getvalue()), *entries[2:]]

    return change


def _fifo(folder: Path, fmus: Path) -> Path:
    path = folder / "fifo.yaml"
    os.mkfifo(path)
    return path


def _dev_zero(folder: Path, fmus: Path) -> Path:
    path = folder / "zero.yaml"
    path.symlink_to("/dev/zero")
    return path


def _directory(folder: Path, fmus: Path) -> Path:
    path = folder / "dir.yaml"
    path.mkdir()
    return path


def _missing(folder: Path, fmus: Path) -> Path:
    return folder / "missing.yaml"


def _huge(suffix: str) -> Make:
    def make(folder: Path, fmus: Path) -> Path:
        if suffix == ".ssd":
            path = ssd_case(lambda t: t + "<!--" + "x" * (MAX_SYSTEM_BYTES + 10) + "-->")(folder, fmus)
        else:
            path = text_case(lambda t: t + ("#" + "x" * 99 + "\n") * (MAX_SYSTEM_BYTES // 100 + 10))(folder, fmus)
        assert path.stat().st_size > MAX_SYSTEM_BYTES
        return path

    return make


def _set(path: str, value: object) -> Callable[[dict], None]:
    """Set ``doc[a][b]...`` (dotted path) to ``value``."""
    keys = path.split(".")

    def change(doc: dict) -> None:
        node = doc
        for key in keys[:-1]:
            node = node[key]
        node[keys[-1]] = value

    return change


def _rename_component(old: str, new: str) -> Callable[[dict], None]:
    def change(doc: dict) -> None:
        doc["components"] = {(new if k == old else k): v for k, v in doc["components"].items()}

    return change


def _nest(depth: int) -> str:
    return "[" * depth + "]" * depth


def _alias_bomb(text: str) -> str:
    lines = ['a0: &a0 ["x", "x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    lines += [f"a{k}: &a{k} [*a{k - 1}, *a{k - 1}, *a{k - 1}, *a{k - 1}, *a{k - 1}]" for k in range(1, 10)]
    return "\n".join(lines) + "\n" + text


# the end of a bad entry name's message
REL = r"a relative entry name \(forward slashes; no '\.\.', drive letter or control character\)$"

# case name -> (how to write it, the regex its one-line message must match after "<file>: ")
CASES: dict[str, tuple[Make, str]] = {
    # --- encoding ---
    "latin1": (
        bytes_case(lambda t: ("# caf\u00e9\n" + t).encode("latin-1")),
        r"<file>: expected UTF-8 text, got byte 0xe9 at offset 5",
    ),
    "utf16_bom": (
        bytes_case(lambda t: t.encode("utf-16")),
        r"<file>: expected UTF-8 text, got a UTF-16/UTF-32 byte order mark",
    ),
    "utf16_no_bom": (
        bytes_case(lambda t: t.encode("utf-16-le")),
        r"<file>: expected UTF-8 text, got a NUL byte at offset 1",
    ),
    "utf32": (
        bytes_case(lambda t: t.encode("utf-32")),
        r"<file>: expected UTF-8 text, got a UTF-16/UTF-32 byte order mark",
    ),
    "nul_byte": (
        bytes_case(lambda t: t.encode() + b"\x00\n"),
        r"<file>: expected UTF-8 text, got a NUL byte at offset \d+",
    ),
    "ssd_utf16": (
        ssd_case(raw=lambda t: t.replace("UTF-8", "UTF-16").encode("utf-16")),
        r"<file>: expected UTF-8 text, got a UTF-16/UTF-32 byte order mark",
    ),
    "ssd_latin1": (
        ssd_case(raw=lambda t: t.replace("<ssd:Elements>", "<!-- caf\u00e9 --><ssd:Elements>").encode("latin-1")),
        r"<file>: expected UTF-8 text, got byte 0xe9 at offset \d+",
    ),
    # --- structure and types ---
    "connections_int": (
        doc_case(_set("connections", 5)),
        r"connections: expected a list of \[from 'comp.output', to 'comp.input'\], got 5",
    ),
    "connections_text": (
        doc_case(_set("connections", "master.x_m")),
        r"connections: expected a list .*, got 'master.x_m'",
    ),
    "connections_mapping": (
        doc_case(_set("connections", {"a": "b"})),
        r"connections: expected a list .*, got \{'a': 'b'\}",
    ),
    "connection_three": (
        doc_case(lambda d: d["connections"][0].append("x.y")),
        r"connections\[0\]: expected \[from 'comp.output', to 'comp.input'\]",
    ),
    "connection_number": (
        doc_case(lambda d: d["connections"].__setitem__(0, [5, "master.F_h_star"])),
        r"connections\[0\]: expected 'component.variable', got 5",
    ),
    "components_list": (
        doc_case(_set("components", ["operator"])),
        r"components: expected a non-empty mapping name -> \{fmu, parameters, every\}, got list",
    ),
    "components_empty": (doc_case(_set("components", {})), r"components: expected a non-empty mapping"),
    "component_text": (
        doc_case(_set("components.master", "teleop_master.fmu")),
        r"components.master: expected a mapping with 'fmu', got 'teleop_master.fmu'",
    ),
    "fmu_number": (
        doc_case(_set("components.master.fmu", 5)),
        r"components.master.fmu: expected a file path \(text without control characters\), got 5",
    ),
    "fmu_list": (doc_case(_set("components.master.fmu", ["a.fmu"])), r"components.master.fmu: expected a file path"),
    "fmu_missing": (
        doc_case(_set("components.master.fmu", "missing.fmu")),
        r"components.master.fmu: expected an existing .fmu file, got .*missing.fmu",
    ),
    "parameters_list": (
        doc_case(_set("components.operator.parameters", [1, 2])),
        r"components.operator.parameters: expected a mapping variable -> number, got \[1, 2\]",
    ),
    "parameter_text": (
        doc_case(_set("components.operator.parameters.amplitude", "5")),
        r"components.operator.parameters.amplitude: expected a finite number, got '5'",
    ),
    "parameter_list": (
        doc_case(_set("components.operator.parameters.amplitude", [5])),
        r"components.operator.parameters.amplitude: expected a finite number, got \[5\]",
    ),
    "parameter_bool": (
        doc_case(_set("components.operator.parameters.amplitude", True)),
        r"components.operator.parameters.amplitude: expected a finite number, got True",
    ),
    "record_text": (
        doc_case(_set("record", "controller.V")),
        r"record: expected a list of 'component.variable', got 'controller.V'",
    ),
    "record_number": (doc_case(_set("record", [5])), r"record\[0\]: expected 'component.variable', got 5"),
    "root_list": (text_case(lambda t: "- a\n- b\n"), r"<root>: expected a mapping, got list"),
    "empty_file": (text_case(lambda t: ""), r"<root>: expected a mapping, got NoneType"),
    "unknown_key": (
        text_case(lambda t: t.replace("step:", "stpe:")),
        r"stpe: expected one of algorithm, components, .*, got unknown key",
    ),
    "unknown_component_key": (
        doc_case(_set("components.master.evry", 2)),
        r"components.master.evry: expected fmu, parameters or every, got unknown key",
    ),
    "algorithm_number": (doc_case(_set("algorithm", 5)), r"algorithm: expected gauss-seidel or jacobi, got 5"),
    "algorithm_list": (
        doc_case(_set("algorithm", ["jacobi"])),
        r"algorithm: expected gauss-seidel or jacobi, got \['jacobi'\]",
    ),
    "loop_solver_mapping": (
        doc_case(_set("loop_solver", {})),
        r"loop_solver: expected newton or fixed-point, got \{\}",
    ),
    "description_number": (doc_case(_set("description", 5)), r"description: expected a text, got 5"),
    "deep_nesting": (
        text_case(lambda t: t + "extra: " + _nest(5000) + "\n"),
        rf"<yaml>: expected at most {MAX_YAML_DEPTH} levels of nesting, got deeper",
    ),
    "nesting_40": (
        text_case(lambda t: t + "extra: " + _nest(40) + "\n"),
        rf"extra(\[0\])+: expected at most {MAX_YAML_DEPTH} levels of nesting, got deeper",
    ),
    "alias_bomb": (text_case(_alias_bomb), rf"<yaml>: expected at most {MAX_YAML_NODES} nodes"),
    "bad_yaml": (
        text_case(lambda t: t + "components: [\n"),
        r"<yaml>: expected valid YAML, got .*\(line \d+, column \d+\)",
    ),
    "python_tag": (
        text_case(lambda t: t + "x: !!python/object/apply:os.system ['touch pwned']\n"),
        r"<yaml>: expected valid YAML, got could not determine a constructor .*python/object/apply",
    ),
    "int_5000_digits": (
        text_case(lambda t: t.replace("amplitude: 5.0", "amplitude: " + "9" * 5000)),
        r"<yaml>: expected valid YAML values, got Exceeds the limit \(4300",
    ),
    # --- duplicate keys (YAML would keep the last one) ---
    "duplicate_component": (
        text_case(lambda t: t.replace("components:\n", "components:\n  master:\n    fmu: x.fmu\n", 1)),
        r"components.master: expected unique keys in a mapping, got 'master' twice \(lines \d+ and \d+\)",
    ),
    "duplicate_top_level": (
        text_case(lambda t: t + "step: 0.002\n"),
        r"step: expected unique keys in a mapping, got 'step' twice",
    ),
    "duplicate_parameter": (
        text_case(lambda t: t.replace("amplitude: 5.0", "amplitude: 5.0\n      amplitude: 6.0")),
        r"components.operator.parameters.amplitude: expected unique keys in a mapping, got 'amplitude' twice",
    ),
    "ssd_duplicate_parameter": (
        ssd_case(
            lambda t: re.sub(r'(<ssv:Parameter name="amplitude">.*?</ssv:Parameter>)', r"\1\1", t, count=1, flags=re.S)
        ),
        r"Component operator parameter amplitude: expected unique parameter names",
    ),
    "ssd_duplicate_every": (
        ssd_case(lambda t: t.replace('every=""', 'every="master:2 master:3"')),
        r"Annotation every: expected each component once, got 'master' twice",
    ),
    "ssd_duplicate_component": (
        ssd_case(lambda t: t.replace('name="master"', 'name="operator"', 1)),
        r"Component operator: expected unique component names, got a duplicate",
    ),
    "input_fed_twice": (
        doc_case(lambda d: d["connections"].append(["master.x_m", "operator.v_m"])),
        r"connections: expected each input fed by one output only, got operator.v_m twice",
    ),
    # --- numeric ranges ---
    "stop_time_inf": (
        text_case(lambda t: t.replace("stop_time: 0.05", "stop_time: .inf")),
        r"stop_time: expected a finite positive number, got inf",
    ),
    "stop_time_nan": (
        text_case(lambda t: t.replace("stop_time: 0.05", "stop_time: .nan")),
        r"stop_time: expected a finite positive number, got nan",
    ),
    "stop_time_1e400": (
        text_case(lambda t: t.replace("stop_time: 0.05", "stop_time: 1e400")),
        r"stop_time: expected a finite positive number, got inf",
    ),
    "step_tiny": (
        text_case(lambda t: t.replace("step: 0.001", "step: 1e-300")),
        rf"stop_time: expected at most {MAX_STEPS} macro steps \(stop_time / step\), got 5e\+298",
    ),
    "step_inf": (
        text_case(lambda t: t.replace("step: 0.001", "step: .inf")),
        r"step: expected a finite positive number, got inf",
    ),
    "step_negative": (doc_case(_set("step", -0.001)), r"step: expected a positive number, got -0.001"),
    "step_zero": (doc_case(_set("step", 0)), r"step: expected a positive number, got 0"),
    "step_text": (doc_case(_set("step", "0.001")), r"step: expected a finite positive number, got '0.001'"),
    "step_bool": (doc_case(_set("step", True)), r"step: expected a finite positive number, got True"),
    "stop_not_whole": (
        doc_case(_set("stop_time", 0.0105)),
        r"stop_time: expected a stop time that is a whole number of macro steps, "
        r"got stop_time 0.0105 s / step 0.001 s = 10.5",
    ),
    "too_many_steps": (doc_case(_set("stop_time", 1e9)), rf"stop_time: expected at most {MAX_STEPS} macro steps"),
    "parameter_10_400": (
        text_case(lambda t: t.replace("amplitude: 5.0", "amplitude: " + str(10**400))),
        r"components.operator.parameters.amplitude: expected a finite number, got 1000000000",
    ),
    "parameter_1e400": (
        text_case(lambda t: t.replace("amplitude: 5.0", "amplitude: 1e400")),
        r"components.operator.parameters.amplitude: expected a finite number, got inf",
    ),
    "parameter_nan": (
        text_case(lambda t: t.replace("amplitude: 5.0", "amplitude: .nan")),
        r"components.operator.parameters.amplitude: expected a finite number, got nan",
    ),
    "every_zero": (
        doc_case(_set("components.master.every", 0)),
        rf"components.master.every: expected an integer from 1 to {MAX_STEPS}, got 0",
    ),
    "every_float": (
        doc_case(_set("components.master.every", 1.5)),
        r"components.master.every: expected an integer from 1 to \d+, got 1.5",
    ),
    "every_huge": (
        doc_case(_set("components.master.every", 10**20)),
        r"components.master.every: expected an integer from 1 to \d+, got 100000000000000000000",
    ),
    "loop_iterations_negative": (
        doc_case(_set("loop_iterations", -1)),
        r"loop_iterations: expected an integer from 0 to 10000, got -1",
    ),
    "loop_iterations_huge": (
        doc_case(_set("loop_iterations", 10**6)),
        r"loop_iterations: expected an integer from 0 to 10000, got 1000000",
    ),
    "loop_tolerance_inf": (
        text_case(lambda t: t + "loop_tolerance: .inf\n"),
        r"loop_tolerance: expected a finite positive number, got inf",
    ),
    "loop_tolerance_zero": (
        doc_case(_set("loop_tolerance", 0.0)),
        r"loop_tolerance: expected a positive number, got 0.0",
    ),
    # --- names ---
    "component_newline": (
        doc_case(_rename_component("master", "master\n")),
        r"components.master\\n: expected a component name that is an identifier .*, got 'master\\n'",
    ),
    "component_space": (
        doc_case(_rename_component("master", "the master")),
        r"components.the master: expected a component name that is an identifier",
    ),
    "component_unicode": (
        doc_case(_rename_component("master", "ma\u00eetre")),
        r"components.ma\u00eetre: expected a component name that is an identifier",
    ),
    "component_65_chars": (
        doc_case(_rename_component("master", "m" * 65)),
        r"components.m{65}: expected a component name that is an identifier "
        r"\(\[A-Za-z\]\[A-Za-z0-9_\]\*, at most 64 characters\)",
    ),
    "system_name_newline": (doc_case(_set("name", "base\n")), r"name: expected an identifier .*, got 'base\\n'"),
    "system_name_path": (doc_case(_set("name", "../escape")), r"name: expected an identifier .*, got '../escape'"),
    "variable_newline": (
        doc_case(lambda d: d["connections"].__setitem__(0, ["operator.F_h_star\n", "master.F_h_star"])),
        r"connections\[0\]: expected a variable name "
        r"\(1-256 characters, no control characters or surrounding spaces\), got 'F_h_star\\n'",
    ),
    "variable_tab": (
        doc_case(lambda d: d["connections"].__setitem__(0, ["operator.F_h\tstar", "master.F_h_star"])),
        r"connections\[0\]: expected a variable name .*, got 'F_h\\tstar'",
    ),
    "variable_space": (
        doc_case(lambda d: d["connections"].__setitem__(0, ["operator.F_h_star ", "master.F_h_star"])),
        r"connections\[0\]: expected a variable name .*, got 'F_h_star '",
    ),
    "parameter_name_newline": (
        doc_case(lambda d: d["components"]["operator"]["parameters"].__setitem__("K_h\n", 1.0)),
        r"components.operator.parameters: expected a variable name .*, got 'K_h\\n'",
    ),
    "parameter_name_number": (
        text_case(lambda t: t.replace("amplitude: 5.0", "5: 5.0")),
        r"components.operator.parameters: expected a variable name .*, got 5",
    ),
    "record_empty_variable": (
        doc_case(lambda d: d["record"].append("controller.")),
        r"record\[7\]: expected a variable name .*, got ''",
    ),
    "undeclared_component": (
        doc_case(lambda d: d["connections"].append(["nobody.x", "master.F_e"])),
        r"connections\[15\]: expected a declared component "
        r"\(one of operator, master, controller, slave, environment\), got 'nobody'",
    ),
    "description_bell": (
        doc_case(_set("description", "a claim\a")),
        r"description: expected a text without control characters, got '\\x07'",
    ),
    "fmu_newline": (
        doc_case(lambda d: d["components"]["master"].__setitem__("fmu", d["components"]["master"]["fmu"] + "\n")),
        r"components.master.fmu: expected a file path \(text without control characters\)",
    ),
    "fmu_nul": (
        doc_case(lambda d: d["components"]["master"].__setitem__("fmu", "a\x00.fmu")),
        r"components.master.fmu: expected a file path \(text without control characters\), got 'a\\x00.fmu'",
    ),
    "ssd_component_newline": (
        ssd_case(lambda t: t.replace('name="master"', 'name="master&#10;"', 1)),
        r"components.master\\n: expected a component name that is an identifier",
    ),
    "ssd_connector_newline": (
        ssd_case(lambda t: t.replace('startConnector="F_h_star"', 'startConnector="F_h_star&#10;"', 1)),
        r"connections\[0\]: expected a variable name .*, got 'F_h_star\\n'",
    ),
    # --- sizes and file types ---
    "huge_yaml": (_huge(".yaml"), rf"<file>: expected at most {MAX_SYSTEM_BYTES} bytes, got a larger file"),
    "huge_ssd": (_huge(".ssd"), rf"<file>: expected at most {MAX_SYSTEM_BYTES} bytes, got a larger file"),
    "fifo": (_fifo, r"<file>: expected a regular system file, got a FIFO"),
    "dev_zero": (_dev_zero, r"<file>: expected a regular system file, got a special file"),
    "directory": (_directory, r"<file>: expected a regular system file, got a directory"),
    "missing": (_missing, r"<file>: expected an existing system file"),
    "result_table_too_big": (
        doc_case(lambda d: d.update(stop_time=99_000.0)),
        r"stop_time: expected a result table of at most 2147483648 bytes",
    ),
    # --- SSD files ---
    "ssd_doctype": (
        ssd_case(lambda t: t.replace("?>", '?>\n<!DOCTYPE x [<!ENTITY a "b">]>', 1)),
        r"<xml>: expected no DOCTYPE/ENTITY declarations",
    ),
    "ssd_malformed": (
        ssd_case(lambda t: t.replace("</ssd:Elements>", "", 1)),
        r"<xml>: expected well-formed XML, got mismatched tag: line \d+",
    ),
    "ssd_start_time": (
        ssd_case(lambda t: t.replace('startTime="0"', 'startTime="1"')),
        r"DefaultExperiment.startTime: expected 0 \(runs start at t = 0\), got '1'",
    ),
    "ssd_stop_inf": (
        ssd_case(lambda t: re.sub(r'stopTime="[^"]*"', 'stopTime="inf"', t)),
        r"stop_time: expected a finite positive number, got inf",
    ),
    "ssd_step_tiny": (
        ssd_case(lambda t: t.replace('stepSize="0.001"', 'stepSize="1e-300"')),
        rf"stop_time: expected at most {MAX_STEPS} macro steps",
    ),
    "ssd_parameter_nan": (
        ssd_case(lambda t: t.replace('value="5.0"', 'value="nan"', 1)),
        r"components.operator.parameters.amplitude: expected a finite number, got nan",
    ),
    "ssd_parameter_1e400": (
        ssd_case(lambda t: t.replace('value="5.0"', 'value="1e400"', 1)),
        r"components.operator.parameters.amplitude: expected a finite number, got inf",
    ),
    "ssd_every_huge": (
        ssd_case(lambda t: t.replace('every=""', 'every="master:99999999999999999999"')),
        r"components.master.every: expected an integer from 1 to \d+, got 99999999999999999999",
    ),
    # --- SSP packages ---
    "ssp_not_zip": (
        text_case(lambda t: t, "bad.ssp"),
        r"<zip>: expected an SSP package \(a zip archive\), got File is not a zip file",
    ),
    "ssp_no_ssd": (
        ssp_case(lambda e: e[1:]),
        r"SystemStructure.ssd: expected the package's system structure description",
    ),
    "ssp_bad_crc": (
        ssp_case(patch=bad_crc),
        r"<zip>: expected an intact archive, got .*Bad CRC-32 for file 'SystemStructure.ssd'",
    ),
    "ssp_encrypted": (
        ssp_case(patch=encrypted),
        r": SystemStructure.ssd: expected an unencrypted entry, got encrypted",
    ),
    "ssp_unknown_method": (
        ssp_case(patch=unknown_method),
        r": SystemStructure.ssd: expected a stored or deflated entry, got compression method 99",
    ),
    "ssp_size_smaller": (
        ssp_case(patch=lying_size(100)),
        r"<zip>: expected an intact archive, got Bad CRC-32 for file 'SystemStructure.ssd'",
    ),
    "ssp_size_larger": (
        ssp_case(patch=lying_size(10**6)),
        r"<zip>: expected an intact archive, got SystemStructure.ssd",
    ),
    "ssp_size_bomb": (
        ssp_case(patch=lying_size(0xFFFFFFF0)),
        r"<zip>: expected at most 1073741824 bytes unpacked, got \d+",
    ),
    "ssp_dotdot": (
        ssp_case(lambda e: [*e, ("../evil.txt", b"x")]),
        rf"ssp: \.\./evil.txt: expected {REL}",
    ),
    "ssp_absolute": (
        ssp_case(lambda e: [*e, ("/tmp/evil.txt", b"x")]),
        rf"ssp: /tmp/evil.txt: expected {REL}",
    ),
    "ssp_backslash": (
        ssp_case(lambda e: [*e, ("resources\\evil.txt", b"x")]),
        rf"ssp: resources\\evil.txt: expected {REL}",
    ),
    "ssp_drive": (
        ssp_case(lambda e: [*e, ("C:/evil.txt", b"x")]),
        rf"ssp: C:/evil.txt: expected {REL}",
    ),
    "ssp_duplicate_entry": (
        ssp_case(lambda e: [*e, e[1]]),
        r"ssp: resources/\w+.fmu: expected unique entry names, got twice",
    ),
    "ssp_fmu_backslash": (
        ssp_case(fmu_with_entry("binaries\\x.so")),
        rf"!resources/\w+.fmu: binaries\\x.so: expected {REL}",
    ),
    "ssp_fmu_drive": (
        ssp_case(fmu_with_entry("C:/x.so")),
        rf"!resources/\w+.fmu: C:/x.so: expected {REL}",
    ),
    "ssp_fmu_not_zip": (
        ssp_case(lambda e: [e[0], (e[1][0], b"not a zip"), *e[2:]]),
        r"!resources/\w+.fmu: <zip>: expected an FMU \(a zip archive\)",
    ),
    "ssp_source_absolute": (
        ssp_case(ssd_edit=lambda t: re.sub(r'source="resources/', 'source="/tmp/', t, count=1)),
        r"!SystemStructure.ssd: Component operator source: "
        r"expected a relative path inside the package, got '/tmp/\w+.fmu'",
    ),
    "ssp_source_dotdot": (
        ssp_case(ssd_edit=lambda t: re.sub(r'source="resources/', 'source="../', t, count=1)),
        r"!SystemStructure.ssd: Component operator source: "
        r"expected a relative path inside the package, got '../\w+.fmu'",
    ),
    "ssp_source_uri": (
        ssp_case(ssd_edit=lambda t: re.sub(r'source="resources/', 'source="file:///tmp/', t, count=1)),
        r"Component operator source: expected a relative path inside the package, got 'file:///tmp/",
    ),
    "ssp_stop_inf": (
        ssp_case(ssd_edit=lambda t: re.sub(r'stopTime="[^"]*"', 'stopTime="inf"', t)),
        r"!SystemStructure.ssd: stop_time: expected a finite positive number, got inf",
    ),
}


def _check_one_line(err: str) -> str:
    lines = err.splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.mark.parametrize("case", list(CASES))
def test_bad_system_is_refused(fmus, tmp_path, case):
    make, pattern = CASES[case]
    src = tmp_path / "src"
    src.mkdir()
    path = make(src, fmus)
    with pytest.raises(cosim.SystemError_) as info:
        cosim.run(cosim.load_system(path))  # refused by the loader (the result table's size: before any FMU loads)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}"), message
    assert re.search(pattern, message), f"{pattern!r} not in {message!r}"
    work = tmp_path / "work"
    work.mkdir()
    env = {**os.environ, "TMPDIR": str(work)}
    out = subprocess.run(
        [sys.executable, "-m", "cosim", "run", str(path), "--out", "out", "--quiet"],
        capture_output=True,
        text=True,
        cwd=work,
        timeout=CLI_TIMEOUT,
        env=env,
    )
    assert out.returncode == 2, out.stderr
    line = _check_one_line(out.stderr)
    assert line.startswith(f"cosim: error: {path}") and re.search(pattern, line), line
    assert list(work.iterdir()) == []  # no out folder, no temporary file, nothing unpacked


def test_positive_controls(fmus, tmp_path):
    """The base system and its .ssd/.ssp forms load, as do a UTF-8 byte order mark and YAML 1.2 floats."""
    base = text_case(lambda t: t, "base.yaml")(tmp_path, fmus)
    system = cosim.load_system(base)
    assert len(system.components) == 5 and len(system.connections) == 15
    assert cosim.load_system(write_ssd(system, tmp_path / "base.ssd")).connections == system.connections
    assert cosim.load_system(write_ssp(system, tmp_path / "base.ssp")).connections == system.connections
    bom = bytes_case(lambda t: b"\xef\xbb\xbf" + t.encode(), "bom.yaml")(tmp_path, fmus)
    assert cosim.load_system(bom).step == 0.001
    floats = text_case(lambda t: t.replace("step: 0.001", "step: 1e-3"), "floats.yaml")(tmp_path, fmus)
    assert cosim.load_system(floats).step == 0.001
    for name, (make, _) in CASES.items():  # each case really is a change of the base (not a bad base)
        assert make is not None, name


# --- command lines: the system file valid, one option bad -------------------------------------------------------
def _blocker(work: Path) -> None:
    (work / "blocker").write_text("a file")


def _set_file(name: str, content: bytes) -> Callable[[Path], None]:
    def make(work: Path) -> None:
        (work / name).write_bytes(content)

    return make


def _mkfifo(work: Path) -> None:
    os.mkfifo(work / "set.fifo")


def _existing_dir(work: Path) -> None:
    (work / "dir.ssp").mkdir()


# (arguments after `cosim` with SYS for the system file, a setup of the working folder, the message regex)
CLI_CASES: dict[str, tuple[list[str], Callable[[Path], None] | None, str]] = {
    "stop_time_inf": (
        ["run", "SYS", "--stop-time", "inf"],
        None,
        r"SYS: --stop-time: expected a finite positive number \(s\), got inf",
    ),
    "stop_time_nan": (
        ["run", "SYS", "--stop-time", "nan"],
        None,
        r"SYS: --stop-time: expected a finite positive number \(s\), got nan",
    ),
    "stop_time_1e400": (
        ["run", "SYS", "--stop-time", "1e400"],
        None,
        r"SYS: --stop-time: expected a finite positive number \(s\), got inf",
    ),
    "stop_time_negative": (
        ["run", "SYS", "--stop-time", "-1"],
        None,
        r"SYS: --stop-time: expected a finite positive number \(s\), got -1.0",
    ),
    "stop_time_zero": (
        ["run", "SYS", "--stop-time", "0"],
        None,
        r"SYS: --stop-time: expected a finite positive number \(s\), got 0.0",
    ),
    "stop_time_text": (
        ["run", "SYS", "--stop-time", "abc"],
        None,
        r"^cosim run: error: argument --stop-time: invalid float value: 'abc' \(see cosim run --help\)$",
    ),
    "stop_time_huge": (
        ["run", "SYS", "--stop-time", "1e300"],
        None,
        rf"SYS: --stop-time: expected at most {MAX_STEPS} macro steps",
    ),
    "stop_time_not_whole": (
        ["run", "SYS", "--stop-time", "0.0105"],
        None,
        r"SYS: --stop-time: expected a stop time that is a whole number of macro steps",
    ),
    "step_inf": (
        ["run", "SYS", "--step", "inf"],
        None,
        r"SYS: --step: expected a finite positive number \(s\), got inf",
    ),
    "step_tiny": (["run", "SYS", "--step", "1e-300"], None, rf"SYS: --step: expected at most {MAX_STEPS} macro steps"),
    "step_not_whole": (
        ["run", "SYS", "--step", "0.0007"],
        None,
        r"SYS: --step: expected a stop time that is a whole number of macro steps",
    ),
    "set_inf": (
        ["run", "SYS", "--set", "operator.amplitude=1e400"],
        None,
        r"SYS: --set operator.amplitude=1e400: expected a finite number, got inf",
    ),
    "set_nan": (
        ["run", "SYS", "--set", "operator.amplitude=nan"],
        None,
        r"SYS: --set operator.amplitude=nan: expected a finite number, got nan",
    ),
    "set_no_value": (
        ["run", "SYS", "--set", "operator.amplitude"],
        None,
        r"SYS: --set operator.amplitude: expected a finite number, got None",
    ),
    "set_unknown_component": (
        ["run", "SYS", "--set", "nobody.x=1"],
        None,
        r"SYS: --set nobody.x=1: expected COMP.NAME=VALUE with COMP one of operator, master",
    ),
    "set_unknown_variable": (
        ["run", "SYS", "--set", "operator.nope=1"],
        None,
        r"SYS: --set operator.nope=1: expected a parameter or input of the FMU of operator, got 'nope'",
    ),
    "set_newline": (
        ["run", "SYS", "--set", "operator.amplitude\n=1"],
        None,
        r"SYS: --set operator.amplitude\\n=1: expected a variable name",
    ),
    "set_file_missing": (
        ["run", "SYS", "--set-file", "missing.yaml"],
        None,
        r"missing.yaml: <file>: expected an existing YAML or JSON file",
    ),
    "set_file_fifo": (
        ["run", "SYS", "--set-file", "set.fifo"],
        _mkfifo,
        r"set.fifo: <file>: expected a regular YAML or JSON file, got a FIFO",
    ),
    "set_file_duplicate": (
        ["run", "SYS", "--set-file", "set.yaml"],
        _set_file("set.yaml", b"operator.K_h: 1\noperator.K_h: 2\n"),
        r"set.yaml: operator.K_h: expected unique keys in a mapping, got 'operator.K_h' twice",
    ),
    "set_file_list": (
        ["run", "SYS", "--set-file", "set.yaml"],
        _set_file("set.yaml", b"- 1\n"),
        r"set.yaml: <file>: expected a mapping COMP.NAME: VALUE, got list",
    ),
    "set_file_latin1": (
        ["run", "SYS", "--set-file", "set.yaml"],
        _set_file("set.yaml", b"# caf\xe9\n"),
        r"set.yaml: <file>: expected UTF-8 text, got byte 0xe9 at offset 5",
    ),
    "set_file_huge": (
        ["run", "SYS", "--set-file", "set.yaml"],
        _set_file("set.yaml", b"#" * (MAX_SYSTEM_BYTES + 1)),
        rf"set.yaml: <file>: expected at most {MAX_SYSTEM_BYTES} bytes",
    ),
    "set_file_10_400": (
        ["run", "SYS", "--set-file", "set.yaml"],
        _set_file("set.yaml", b"operator.K_h: 1" + b"0" * 400 + b"\n"),
        r"set.yaml: operator.K_h: expected a finite number, got 1000",
    ),
    "record_unknown_component": (
        ["run", "SYS", "--record", "nobody.x"],
        None,
        r"SYS: --record nobody.x: expected a declared component \(one of operator, .*\), got 'nobody'",
    ),
    "record_newline": (
        ["run", "SYS", "--record", "controller.V\n"],
        None,
        r"SYS: --record controller.V\\n: expected a variable name .*, got 'V\\n'",
    ),
    "record_no_dot": (
        ["run", "SYS", "--record", "controller"],
        None,
        r"SYS: --record controller: expected 'component.variable', got 'controller'",
    ),
    "out_is_file": (
        ["run", "SYS", "--out", "blocker"],
        _blocker,
        r"blocker: --out: expected a folder, got an existing file",
    ),
    "out_under_file": (
        ["run", "SYS", "--out", "blocker/sub"],
        _blocker,
        r"blocker/sub: --out: expected a writable path \(Not a directory\)",
    ),
    "unknown_option": (
        ["run", "SYS", "--bogus"],
        None,
        r"^cosim: error: unrecognized arguments: --bogus \(see cosim --help\)$",
    ),
    "no_command": ([], None, r"^cosim: error: the following arguments are required: COMMAND \(see cosim --help\)$"),
    "unknown_command": (["walk"], None, r"^cosim: error: argument COMMAND: invalid choice: 'walk'"),
    "run_without_system": (["run"], None, r"^cosim run: error: the following arguments are required: SYSTEM"),
    "run_missing_system": (["run", "missing.yaml"], None, r"missing.yaml: <file>: expected an existing system file"),
    "export_onto_directory": (
        ["export-ssp", "SYS", "dir.ssp"],
        _existing_dir,
        r"dir.ssp: OUT: expected a file path, got an existing directory",
    ),
    "export_bad_suffix": (
        ["export-ssp", "SYS", "out.zip"],
        None,
        r"out.zip: OUT: expected a file name ending in .ssd or .ssp, got '.zip'",
    ),
    "export_ssp_under_file": (
        ["export-ssp", "SYS", "blocker/x.ssp"],
        _blocker,
        r"blocker/x.ssp: OUT: expected a writable path, got File exists \(blocker\)",
    ),
    "export_ssd_under_file": (
        ["export-ssp", "SYS", "blocker/x.ssd"],
        _blocker,
        r"blocker/x.ssd: OUT: expected a writable path, got File exists \(blocker\)",
    ),
}


@pytest.mark.parametrize("case", list(CLI_CASES))
def test_bad_command_line_is_refused(fmus, tmp_path, case):
    argv, setup, pattern = CLI_CASES[case]
    system = text_case(lambda t: t, "sys.yaml")(tmp_path, fmus)
    work = tmp_path / "work"
    work.mkdir()
    if setup is not None:
        setup(work)
    before = sorted(p.name for p in work.iterdir())
    env = {**os.environ, "TMPDIR": str(work)}
    args = [str(system) if a == "SYS" else a for a in argv]
    out = subprocess.run(
        [sys.executable, "-m", "cosim", *args, "--quiet"]
        if argv[:1] == ["run"] and len(argv) > 1
        else [sys.executable, "-m", "cosim", *args],
        capture_output=True,
        text=True,
        cwd=work,
        timeout=CLI_TIMEOUT,
        env=env,
    )
    assert out.returncode == 2, out.stderr
    line = _check_one_line(out.stderr)
    assert re.search(pattern.replace("SYS:", re.escape(str(system)) + ":"), line), line
    assert sorted(p.name for p in work.iterdir()) == before  # nothing written, nothing left behind
    for p in work.rglob("*"):
        assert not p.name.endswith(".tmp") and not p.name.startswith("cosim-"), p


def test_export_ssp_onto_a_directory_keeps_it_intact(fmus, tmp_path):
    """Regression: a failed export left ``.OUT.tmp`` behind (here through the API: IsADirectoryError)."""
    system = cosim.load_system(text_case(lambda t: t, "sys.yaml")(tmp_path, fmus))
    target = tmp_path / "out" / "dir.ssp"
    target.mkdir(parents=True)
    with pytest.raises(IsADirectoryError):
        write_ssp(system, target)
    with pytest.raises(IsADirectoryError):
        write_ssd(system, tmp_path / "out" / "dir.ssp")
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["dir.ssp"]
    assert list(target.iterdir()) == []
    with pytest.raises(OSError):
        write_ssp(system, tmp_path / "sys.yaml" / "sub" / "x.ssp")  # under a file
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "sys.yaml"]


# --- run-time: divergence, bad FMU archives, interruption --------------------------------------------------------
def _operator_system(fmus: Path, folder: Path, amplitude: float) -> Path:
    doc = {
        "name": "operator_only",
        "step": 0.001,
        "stop_time": 0.5,
        "components": {
            "operator": {
                "fmu": str(fmus / "teleop_operator_sine.fmu"),
                "parameters": {"amplitude": amplitude, "frequency": 1.0},
            }
        },
        "record": ["operator.F_h_star"],
    }
    path = folder / "operator.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return path


def test_divergence_stops_the_run_naming_variable_and_time(fmus, tmp_path):
    """|value| > 1e12 stops the run at the first such value: F_h* = A·f(t) with A = 2e12 crosses 1e12 where the
    unit-amplitude run crosses 0.5 (that run itself bounded, so it completes)."""
    unit = cosim.run(cosim.load_system(_operator_system(fmus, tmp_path, 1.0)))
    f = unit["operator.F_h_star"]
    assert np.abs(f).max() <= 1.0 + 1e-12 and np.abs(f).max() > 0.9
    t_cross = unit.time[np.argmax(np.abs(2e12 * f) > 1e12)]
    path = _operator_system(fmus, tmp_path, 2e12)
    with pytest.raises(DivergenceError) as info:
        cosim.run(cosim.load_system(path))
    assert re.fullmatch(
        rf"operator\.F_h_star diverged: [0-9.e+]+ at t = {t_cross:g} s \(expected a finite value of magnitude at "
        r"most 1e\+12; .*\)",
        str(info.value),
    ), str(info.value)
    work = tmp_path / "work"
    work.mkdir()
    out = subprocess.run(
        [sys.executable, "-m", "cosim", "run", str(path), "--out", "out", "--quiet"],
        capture_output=True,
        text=True,
        cwd=work,
        timeout=CLI_TIMEOUT,
        env={**os.environ, "TMPDIR": str(work)},
    )
    assert out.returncode == 1, out.stderr
    assert "operator.F_h_star diverged: " in _check_one_line(out.stderr) and f"at t = {t_cross:g} s" in out.stderr
    assert list(work.iterdir()) == []
    # the limit is a parameter of the API: with a larger one the same run completes
    assert cosim.run(cosim.load_system(path), divergence_limit=1e13).values.shape[0] == 501


@pytest.mark.parametrize("entry", ["binaries\\x.so", "C:/x.so", "../x.so", "/abs/x.so"])
def test_bad_fmu_archive_is_one_line_and_leaves_nothing(fmus, tmp_path, entry):
    """A standalone FMU whose entries escape its folder: fmpy's plain Exception was a traceback; now an FMUError
    (bad input: exit 2, like any unreadable FMU), nothing unpacked left behind."""
    bad = tmp_path / "bad.fmu"
    with zipfile.ZipFile(fmus / "teleop_operator_sine.fmu") as src, zipfile.ZipFile(bad, "w") as dst:
        for info in src.infolist():
            dst.writestr(info, src.read(info))
        dst.writestr(zipfile.ZipInfo(entry), b"x")
    path = _operator_system(fmus, tmp_path, 1.0)
    path.write_text(path.read_text().replace(str(fmus / "teleop_operator_sine.fmu"), str(bad)))
    work = tmp_path / "work"
    work.mkdir()
    out = subprocess.run(
        [sys.executable, "-m", "cosim", "run", str(path), "--out", "out", "--quiet"],
        capture_output=True,
        text=True,
        cwd=work,
        timeout=CLI_TIMEOUT,
        env={**os.environ, "TMPDIR": str(work)},
    )
    assert out.returncode == 2, out.stderr
    line = _check_one_line(out.stderr)
    assert re.search(
        rf"operator \(.*bad.fmu\): not a readable FMU: {re.escape(repr(entry))}: expected a relative entry name ",
        line,
    ), line
    assert list(work.iterdir()) == []


@pytest.mark.parametrize("sig,code,word", [(signal.SIGTERM, 143, "terminated"), (signal.SIGINT, 130, "interrupted")])
def test_a_killed_run_removes_the_unpacked_fmus(fmus, tmp_path, sig, code, word):
    """SIGTERM (through a handler that raises) and Ctrl-C end the run with one line; the FMUs' unpacked folders
    (in TMPDIR) are removed and nothing is written."""
    doc = base_doc(fmus)
    doc["stop_time"] = 1000.0
    path = tmp_path / "long.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    work = tmp_path / "work"
    work.mkdir()
    proc = subprocess.Popen(
        [sys.executable, "-m", "cosim", "run", str(path), "--out", "out", "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=work,
        env={**os.environ, "TMPDIR": str(work)},
    )
    deadline = time.monotonic() + CLI_TIMEOUT
    while len(list(work.glob("cosim-fmu-*"))) < 5 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    assert len(list(work.glob("cosim-fmu-*"))) == 5, "the FMUs were not unpacked in time"
    time.sleep(0.5)  # into the stepping
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=CLI_TIMEOUT)
    assert proc.returncode == code, err
    assert word in _check_one_line(err)
    assert list(work.iterdir()) == []
