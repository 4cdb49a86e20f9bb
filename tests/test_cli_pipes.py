"""Both command lines end quietly (exit 0, nothing on stderr) when their reader goes away (``| head``)."""

from __future__ import annotations

import subprocess
import sys

import pytest
from conftest import EXAMPLES


@pytest.mark.parametrize(
    "command",
    [
        ["modelgen", "derive", str(EXAMPLES / "puma560.yaml"), "--json"],
        ["modelgen", "examples"],
        ["cosim", "check", "--list"],
    ],
    ids=["modelgen-derive-json", "modelgen-examples", "cosim-check-list"],
)
def test_output_into_a_closed_pipe(command: list[str]) -> None:
    proc = subprocess.Popen(
        [sys.executable, "-m", command[0], *command[1:]], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # the reader is gone before the first byte
    err = proc.stderr.read().decode()
    assert proc.wait() == 0 and err == "", err
