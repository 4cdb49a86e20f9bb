"""Shared fixtures: example paths and derived models (derived once per session)."""

from __future__ import annotations

from pathlib import Path

import pytest

import modelgen

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples" / "robots"


@pytest.fixture(scope="session")
def planar2():
    """The paper's two-link arm, derived."""
    return modelgen.derive(modelgen.load_robot(EXAMPLES / "planar2.yaml"))
