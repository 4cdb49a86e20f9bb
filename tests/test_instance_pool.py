"""cosim.master.InstancePool: FMU instances kept between runs and reset (fmi2Reset / fmi3Reset) give the same
results, bit for bit, as fresh instances, for every shipped scenario; parameters of an earlier run do not leak
into the next (the reset restores every start value); a failed run's instances are freed, not kept."""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

import cosim
from cosim.master import CosimError, InstancePool
from cosim.sweep import with_parameters

SYSTEMS = ROOT / "examples" / "systems"
STOP = 0.3  # s: long enough for every scenario to move (operators start by 10 ms), short for the suite
SHIPPED = sorted(p.stem for p in SYSTEMS.glob("*.yaml"))


@pytest.fixture(scope="module")
def tree(check_fmus, tmp_path_factory) -> Path:
    """The shipped system files in examples/systems/ of a tree whose generated/ holds the FMI 2 FMUs they use."""
    if shutil.which("gcc") is None:
        pytest.skip("needs gcc")
    root = tmp_path_factory.mktemp("pool_tree")
    (root / "examples" / "systems").mkdir(parents=True)
    for path in SYSTEMS.glob("*.yaml"):
        shutil.copy(path, root / "examples" / "systems" / path.name)
    (root / "generated").symlink_to(check_fmus, target_is_directory=True)
    return root


def _system(tree: Path, name: str) -> cosim.System:
    return replace(cosim.load_system(tree / "examples" / "systems" / f"{name}.yaml"), stop_time=STOP)


@pytest.mark.parametrize("name", SHIPPED)
def test_reset_instances_run_as_fresh_ones(tree, name):
    """Three runs through one pool (the second and third on reset instances) equal a run on fresh instances to
    the bit: time, integrator states, delay buffers, estimates and time-varying profiles all start again."""
    system = _system(tree, name)
    fresh = cosim.run(system)
    assert np.abs(fresh.values).max() > 1e-6  # the run does move
    with InstancePool() as pool:
        for k in range(3):
            again = cosim.run(system, pool=pool)
            assert again.names == fresh.names
            np.testing.assert_array_equal(again.values, fresh.values, err_msg=f"{name}, run {k + 1} through the pool")
        assert pool.created == len(system.components)
        assert pool.reused == 2 * len(system.components)
        assert len(pool) == len(system.components)  # every instance handed back after each run


#: (system, parameter changed in the first run, its value): one per FMU family with state a reset must clear
OFF_DEFAULT = [
    ("teleop_d_wave", "channel.delay", 0.02),
    ("teleop_d_wave", "channel.b", 7.0),
    ("teleop_a_adaptive", "operator.amplitude", 3.0),
    ("teleop_e_two_link_slave", "controller.KD[1]", 55.0),
    ("planar2_slotine_li", "plant.M2", 1.7),
]


@pytest.mark.parametrize(("name", "param", "value"), OFF_DEFAULT)
def test_parameters_of_an_earlier_run_do_not_leak(tree, name, param, value):
    """A run with one parameter off its FMU start value, then a run that does not set it (so it must be back at
    its start value), both through the pool: the second equals a fresh run with the start value set explicitly,
    and the first differs from it (the parameter matters)."""
    system = _system(tree, name)
    system = with_parameters(system, [param], [_start(system, param)])  # the FMU's start value, set explicitly
    changed = with_parameters(system, [param], [value])
    fresh = cosim.run(system)
    with InstancePool() as pool:
        first = cosim.run(changed, pool=pool)
        second = cosim.run(replace(system, components=_without(system, param)), pool=pool)
    reference = cosim.run(replace(system, components=_without(system, param)))
    np.testing.assert_array_equal(reference.values, fresh.values)  # the start value is the system's value
    np.testing.assert_array_equal(second.values, fresh.values)
    assert np.abs(first.values - fresh.values).max() > 1e-6 * max(1.0, np.abs(fresh.values).max())


def _start(system: cosim.System, param: str) -> float:
    """The FMU's start value of ``param`` (from its modelDescription)."""
    from fmpy import read_model_description

    comp, var = param.split(".", 1)
    md = read_model_description(str(system.components[comp].fmu))
    return float(next(v.start for v in md.modelVariables if v.name == var))


def _without(system: cosim.System, param: str) -> dict:
    """The system's components with ``param`` left at its FMU start value (not set by the run)."""
    comp, var = param.split(".", 1)
    spec = system.components[comp]
    return {**system.components, comp: replace(spec, parameters={k: v for k, v in spec.parameters.items() if k != var})}


def test_a_failed_run_frees_its_instances(tree):
    """A run that fails (an FMU refuses a parameter value at initialisation) keeps none of its instances; the
    pool then serves the next good run with new ones, and that run equals a fresh one."""
    system = _system(tree, "teleop_d_wave")
    good = cosim.run(system)
    with InstancePool() as pool:
        cosim.run(system, pool=pool)
        assert len(pool) == len(system.components)
        bad = with_parameters(system, ["channel.delay"], [-1.0])
        with pytest.raises(CosimError, match="channel"):
            cosim.run(bad, pool=pool)
        # the components instantiated before the failing one and the failing one are freed: not handed back
        assert len(pool) < len(system.components)
        again = cosim.run(system, pool=pool)
        np.testing.assert_array_equal(again.values, good.values)
        assert len(pool) == len(system.components)
    assert len(pool) == 0  # closed


def test_logging_runs_bypass_the_pool(tree):
    """A run with fmi_log instantiates with logging on: it takes nothing from the pool and gives nothing back."""
    system = _system(tree, "teleop_d_wave")
    messages: list[str] = []
    with InstancePool() as pool:
        cosim.run(system, pool=pool, fmi_log=messages.append)
        assert len(pool) == 0 and pool.created == 0
