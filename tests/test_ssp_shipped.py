"""The shipped scenarios as SSP 1.0 ``.ssd`` files (examples/systems/*.ssd).

Each compact YAML system has an ``.ssd`` next to it that references the FMI 2 component FMUs by relative
paths.  Checked here: every ``.ssd`` validates against the SSP 1.0 XML schema (the XSD that FMPy ships),
describes exactly the system of its YAML twin, and another SSP importer — FMPy's ``simulate_ssp`` —
loads the shipped file unchanged and reproduces our Jacobi co-simulation.
"""

from __future__ import annotations

import shutil
import zipfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

import cosim

SYSTEMS = ROOT / "examples" / "systems"
YAMLS = sorted(SYSTEMS.glob("*.yaml"))


def _components(ssd: Path) -> list:
    from lxml import etree

    return list(etree.parse(str(ssd)).getroot().iter("{*}Component"))


def _mirror(tmp_path: Path, yaml_path: Path) -> tuple[Path, Path]:
    """Copy a YAML system and its .ssd into tmp_path/examples/systems, with empty files standing in for the
    FMUs at the same relative places (structure only: the loaders check that the files exist)."""
    dst = tmp_path / "examples" / "systems"
    dst.mkdir(parents=True, exist_ok=True)
    ssd = yaml_path.with_suffix(".ssd")
    for src in (yaml_path, ssd):
        shutil.copy(src, dst / src.name)
    text = yaml_path.read_text()
    import yaml

    for spec in yaml.safe_load(text)["components"].values():
        fake = (dst / spec["fmu"]).resolve()
        fake.parent.mkdir(parents=True, exist_ok=True)
        fake.touch()
    return dst / yaml_path.name, dst / ssd.name


def test_every_yaml_scenario_ships_an_ssd():
    missing = [p.name for p in YAMLS if not p.with_suffix(".ssd").is_file()]
    assert not missing, f"run `cosim export-ssp` for {missing}"


@pytest.mark.parametrize("yaml_path", YAMLS, ids=[p.stem for p in YAMLS])
def test_shipped_ssd_is_valid_ssp_and_equals_its_yaml(yaml_path, tmp_path):
    from fmpy.ssp.ssd import validate_tree
    from lxml import etree

    ssd = yaml_path.with_suffix(".ssd")
    validate_tree(etree.parse(str(ssd)).getroot(), "SystemStructureDescription.xsd")  # raises if invalid
    for comp in etree.parse(str(ssd)).getroot().iter("{*}Component"):
        source = comp.get("source")
        assert not Path(source).is_absolute() and source.endswith(".fmu"), source
        assert "/fmi3/" not in source  # FMI 2 component FMUs
    y, s = _mirror(tmp_path, yaml_path)
    a, b = cosim.load_system(y), cosim.load_system(s)
    assert a.name == b.name
    settings = ("step", "stop_time", "algorithm", "loop_tolerance", "loop_iterations", "loop_solver", "description")
    assert [getattr(a, k) for k in settings] == [getattr(b, k) for k in settings]
    assert a.components == b.components
    assert a.connections == b.connections
    assert a.record == b.record


@pytest.fixture(scope="module")
def wave_tree(tmp_path_factory) -> Path:
    """A tree like the repository's: the shipped scenario (d) wave-variable files in examples/systems/, its FMI 2
    FMUs built into generated/teleop/fmi2/."""
    from modelgen.fmu.build import build_fmu
    from modelgen.fmu.teleop import teleop_components

    if shutil.which("gcc") is None:
        pytest.skip("needs gcc")
    tree = tmp_path_factory.mktemp("wave_tree")
    systems = tree / "examples" / "systems"
    systems.mkdir(parents=True)
    fmus = tree / "generated" / "teleop" / "fmi2"
    fmus.mkdir(parents=True)
    shipped = SYSTEMS / "teleop_d_wave.ssd"
    wanted = {Path(c.get("source")).stem for c in _components(shipped)}
    for comp in teleop_components():
        if comp.model_identifier in wanted:
            build_fmu(comp, 2, fmus / f"{comp.model_identifier}.fmu")
    assert {p.stem for p in fmus.iterdir()} == wanted
    for src in (shipped, shipped.with_suffix(".yaml")):
        shutil.copy(src, systems / src.name)
    return tree


def _fmpy_parameter_set(ssp: Path):
    """FMPy parses the inline ParameterBindings of an .ssd but its simulate_ssp applies only an explicit parameter
    set: the values FMPy's own reader found in the file."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, find_components, read_ssd

    values = []
    for comp in find_components(read_ssd(str(ssp)).system):
        for binding in comp.parameterBindings:
            for pset in binding.parameterValues:
                values += [Parameter(name=f"{comp.name}.{p.name}", type="Real", value=p.value) for p in pset.parameters]
    assert {"operator.amplitude", "channel.delay", "tracker.Kp"} <= {p.name for p in values}
    return ParameterSet(parameters=values), len(values)


def _agree_with_fmpy(theirs, ours, stop: float, h: float) -> None:
    """FMPy's row at time t holds the outputs after the step from t."""
    n = len(theirs)
    assert n == round(stop / h)
    for name in ("master.x_m", "master.v_m", "slave.x_s", "slave.v_s", "environment.F_e", "tracker.tau_s"):
        mine = np.asarray(ours[name])[1 : n + 1]
        assert np.abs(mine).max() > 1e-6, name  # the run does move
        np.testing.assert_allclose(theirs[name], mine, rtol=1e-12, atol=1e-14 * np.abs(mine).max(), err_msg=name)


def test_fmpy_ssp_importer_runs_the_shipped_ssd_unchanged(wave_tree, tmp_path, monkeypatch):
    """FMPy reads the shipped scenario (d) wave-variable ``.ssd`` (packed as SystemStructure.ssd, byte for byte)
    and runs it with its own master, a Jacobi scheme that starts the connectors at 0 and solves no algebraic
    loops (this system has none; the operator starts pushing at 10 ms, so every output is 0 at t = 0): it must
    agree with our Jacobi run to rounding."""
    import fmpy.ssp.simulation as fs

    ssd = wave_tree / "examples" / "systems" / "teleop_d_wave.ssd"
    ssp = tmp_path / "teleop_d_wave.ssp"
    with zipfile.ZipFile(ssp, "w") as zf:
        zf.write(ssd, "SystemStructure.ssd")
    real_extract = fs.extract

    def extract(filename, *args, **kwargs):
        # FMPy resolves component sources against the folder the .ssp is unpacked to: unpack it next to the
        # shipped .ssd so that its relative paths ../../generated/teleop/fmi2/*.fmu resolve as they do in the repo.
        if str(filename).endswith(".ssp"):
            unpacked = tmp_path / "unpacked" / "examples" / "systems"
            unpacked.mkdir(parents=True, exist_ok=True)
            (tmp_path / "unpacked" / "generated").mkdir(exist_ok=True)
            if not (tmp_path / "unpacked" / "generated" / "teleop").exists():
                (tmp_path / "unpacked" / "generated" / "teleop").symlink_to(wave_tree / "generated" / "teleop")
            with zipfile.ZipFile(filename) as zf:
                zf.extractall(unpacked)
            return str(unpacked)
        return real_extract(filename, *args, **kwargs)

    monkeypatch.setattr(fs, "extract", extract)
    pset, count = _fmpy_parameter_set(ssp)
    assert count == sum(len(c.parameters) for c in cosim.load_system(ssd).components.values())
    h, stop = 1e-3, 0.5
    theirs = fs.simulate_ssp(str(ssp), stop_time=stop, step_size=h, parameter_set=pset)
    ours = cosim.run(replace(cosim.load_system(ssd), algorithm="jacobi", stop_time=stop, step=h))
    _agree_with_fmpy(theirs, ours, stop, h)


def test_ssp_package_is_self_contained_deterministic_and_runs_in_fmpy(wave_tree, tmp_path):
    """``cosim export-ssp X.yaml X.ssp`` packs SystemStructure.ssd and the FMUs (resources/): the same bytes when
    written twice, the same results as the YAML system when run from the package (in another folder), and FMPy's
    simulate_ssp runs the package as it is (no help needed)."""
    import fmpy.ssp.simulation as fs

    from cosim.ssp import write_ssp

    yaml_path = wave_tree / "examples" / "systems" / "teleop_d_wave.yaml"
    system = cosim.load_system(yaml_path)
    a, b = write_ssp(system, tmp_path / "a" / "wave.ssp"), write_ssp(system, tmp_path / "b" / "wave.ssp")
    assert a.read_bytes() == b.read_bytes()
    with zipfile.ZipFile(a) as zf:
        names = zf.namelist()
    assert names[0] == "SystemStructure.ssd" and len(names) == 1 + len({c.fmu for c in system.components.values()})
    assert all(n.startswith("resources/") and n.endswith(".fmu") for n in names[1:])
    moved = tmp_path / "elsewhere" / "wave.ssp"
    moved.parent.mkdir()
    shutil.move(a, moved)
    packed = cosim.load_system(moved)
    assert packed.components.keys() == system.components.keys() and packed.connections == system.connections
    h, stop = 1e-3, 0.5
    ours = cosim.run(replace(system, stop_time=stop))
    again = cosim.run(replace(packed, stop_time=stop))
    for name in ours.names:
        assert np.array_equal(ours[name], again[name]), name
    pset, _ = _fmpy_parameter_set(moved)
    theirs = fs.simulate_ssp(str(moved), stop_time=stop, step_size=h, parameter_set=pset)
    _agree_with_fmpy(theirs, cosim.run(replace(packed, algorithm="jacobi", stop_time=stop, step=h)), stop, h)


@pytest.mark.parametrize(
    "entries,field",
    [
        ({"resources/x.fmu": b"x"}, "SystemStructure.ssd: expected the package's system structure description"),
        ({"SystemStructure.ssd": b"<x/>", "../evil.fmu": b"x"}, "../evil.fmu: expected a relative entry"),
        ({"SystemStructure.ssd": b"<x/>", "/abs.fmu": b"x"}, "/abs.fmu: expected a relative entry"),
        (None, "<zip>: expected an SSP package"),
    ],
)
def test_bad_ssp_packages_are_one_line_errors(tmp_path, entries, field):
    path = tmp_path / "bad.ssp"
    if entries is None:
        path.write_text("not a zip")
    else:
        with zipfile.ZipFile(path, "w") as zf:
            for name, data in entries.items():
                zf.writestr(name, data)
    with pytest.raises(cosim.SystemError_) as err:
        cosim.load_system(path)
    assert str(err.value) == f"{path}: {field}" or str(err.value).startswith(f"{path}: {field}"), str(err.value)
    assert not (tmp_path / "evil.fmu").exists()
