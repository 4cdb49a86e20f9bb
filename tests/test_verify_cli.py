"""``cosim check``: the listing, the one-line setup errors (exit 2), a real group end to end (its lines, its
report, its figure), and the exit status and report of failing checks and of a group that raises."""

from __future__ import annotations

import math
import os
import re
import shutil

import pytest

import cosim.verify as verify
from cosim.cli import main
from cosim.verify import Check, Group, at_least, at_most, close, relative


def test_relations_pass_and_fail_at_their_bounds():
    assert close("a", "", 1.0, 1.5, 0.5, "").passed and not close("a", "", 1.0, 1.5, 0.49, "").passed
    assert relative("a", "", 99.0, 100.0, 0.01, "").passed and not relative("a", "", 98.9, 100.0, 0.01, "").passed
    assert at_most("a", "", 2.0, 1.0, "", tolerance=1.0).passed and not at_most("a", "", 2.0, 1.0, "").passed
    assert at_least("a", "", 0.0, 1.0, "", tolerance=1.0).passed and not at_least("a", "", 0.0, 1.0, "").passed
    for bad in (math.nan, math.inf):  # a diverged run never passes, whatever the relation
        assert not close("a", "", bad, 0.0, 1e300, "").passed
        assert not at_most("a", "", 0.0, bad, "").passed and not at_least("a", "", bad, 0.0, "").passed
    with pytest.raises(ValueError, match="tolerance must be >= 0"):
        close("a", "", 1.0, 1.0, -1.0, "")
    with pytest.raises(ValueError, match="relation must be one of"):
        Check("a", "", 1.0, 1.0, 0.0, "equal")


def test_list_names_every_group_and_quick_the_fast_ones(capsys):
    assert main(["check", "--list"]) == 0
    listed = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert listed == [g.name for g in verify.groups()]
    assert main(["check", "--list", "--quick"]) == 0
    quick = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert quick == [g.name for g in verify.groups() if g.quick] and 0 < len(quick) < len(listed)
    for family in ("pd_joint", "two_port", "delay", "manipulator", "teleop"):
        assert any(name.startswith(family + ".") for name in quick), family  # every family has a fast check


def test_an_unknown_group_is_one_line_and_exit_2(tmp_path, capsys):
    assert main(["check", "--only", "no_such_group", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--only: expected one of" in err and "'no_such_group'" in err
    assert not (tmp_path / "out").exists()


def test_missing_fmus_are_named_with_the_command_and_nothing_is_written(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["check", "--only", "two_port", "--fmus", str(tmp_path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "FMUs: expected teleop/" in err and "make check-fmus" in err
    assert not out.exists()


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_a_group_end_to_end(check_fmus, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["check", "--only", "pd_joint.quick", "--fmus", str(check_fmus), "--out", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    checks = [line for line in lines if line.startswith(("PASS ", "FAIL "))]
    assert checks and all(line.startswith("PASS pd_joint.") for line in checks)
    assert re.fullmatch(rf"{len(checks)} checks, 0 failed, \d+ s -> .*check\.md", lines[-1])
    md = (out / "check.md").read_text()
    assert md.count("| ✅ |") == len(checks) and "❌" not in md
    for link in re.findall(r"!\[[^]]*\]\(([^)]+)\)", md):
        assert (out / link).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_failures_and_broken_groups_exit_1_and_are_reported(tmp_path, capsys, monkeypatch):
    def failing(ctx):
        return [close("fake.ok", "holds", 1.0, 1.0, 0.0, "exact"), at_most("fake.bound", "1 ≤ 0", 1.0, 0.0, "exact")]

    def broken(ctx):
        raise ZeroDivisionError("no data")

    fake = [Group("fake.checks", "a failing claim", failing), Group("fake.broken", "a group that raises", broken)]
    monkeypatch.setattr(verify, "groups", lambda: fake)
    out = tmp_path / "out"
    assert main(["check", "--fmus", str(tmp_path), "--out", str(out)]) == 1
    printed = capsys.readouterr().out
    assert "PASS fake.ok" in printed and "FAIL fake.bound" in printed
    assert "FAIL fake.broken: the group did not run: ZeroDivisionError: no data" in printed
    assert printed.strip().splitlines()[-1].startswith("2 checks, 2 failed")
    md = (out / "check.md").read_text()
    assert md.count("❌ FAIL") == 1 and "The group failed to run" in md
    umask = os.umask(0)
    os.umask(umask)
    assert (out / "check.md").stat().st_mode & 0o777 == 0o666 & ~umask  # not mkstemp's private 0600
