"""`modelgen generate-teleop`: every teleoperator component FMU, validated, with a manifest."""

from __future__ import annotations

import hashlib
import shutil

import pytest
from fmpy.validation import validate_fmu

from modelgen.generate import generate_teleop

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")


def test_generate_teleop_writes_valid_fmus_and_a_manifest(tmp_path):
    manifest = generate_teleop(tmp_path / "teleop", fmi="3")
    fmus = sorted(manifest["outputs"])
    assert {"fmi3/teleop_master.fmu", "fmi3/channel_wave.fmu", "fmi3/teleop_operator_chirp.fmu"} <= set(fmus)
    for rel in fmus:
        path = tmp_path / "teleop" / rel
        assert hashlib.sha256(path.read_bytes()).hexdigest() == manifest["outputs"][rel]
        assert validate_fmu(str(path)) == [], rel
