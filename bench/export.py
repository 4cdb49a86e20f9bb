"""Export every controller for every target and print a table: code size, RAM, stack, ns per step on the host,
worst deviation from the controller FMU (no timing for the emulated targets: QEMU is not cycle-accurate).

    python bench/export.py [CONTROLLER ...] [--robot examples/robots/planar2.yaml]

Needs the toolchains of the targets (gcc, aarch64-linux-gnu-gcc + qemu-aarch64, arm-none-eabi-gcc +
qemu-system-arm); a target whose tools are missing is skipped.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from modelgen.export import CONTROLLERS, prepare, write_export  # noqa: E402
from modelgen.export.registry import needs_robot  # noqa: E402

TOOLS = {
    "host": ("gcc",),
    "aarch64-linux": ("aarch64-linux-gnu-gcc", "qemu-aarch64"),
    "cortex-m4f": ("arm-none-eabi-gcc", "qemu-system-arm"),
}
CASES = [
    ("host", "double"),
    ("host", "single"),
    ("aarch64-linux", "double"),
    ("aarch64-linux", "single"),
    ("cortex-m4f", "single"),
]


def size_row(readme: str) -> tuple[str, str, str, str]:
    m = re.search(r"\| (\d+) B \| (\d+) B \| (\d+|\?) B \| (\d+|\?) B", readme)
    return m.groups() if m else ("?", "?", "?", "?")


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("controllers", nargs="*", default=list(CONTROLLERS))
    parser.add_argument("--robot", default=str(ROOT / "examples" / "robots" / "planar2.yaml"))
    args = parser.parse_args()
    print(
        f"{'controller':<28}{'target':<15}{'prec':<7}{'flash B':>8}{'RAM B':>7}{'inst B':>8}{'stack B':>8}"
        f"{'ns/step':>9}{'worst dev':>11}"
    )
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.controllers:
            recorded = prepare(name, args.robot if needs_robot(name) else None)
            for target, precision in CASES:
                if not all(shutil.which(t) for t in TOOLS[target]):
                    continue
                made = write_export(recorded, target, precision, Path(tmp) / f"{name}-{target}-{precision}")
                proc = subprocess.run(
                    ["make", "-C", str(made.folder), "test"], capture_output=True, text=True, timeout=600
                )
                out = proc.stdout
                dev = re.search(r"worst deviation (\S+)", out)
                ns = re.search(r"TIME .*?: (\S+) ns per step", out)
                flash, ram, inst, stack = size_row((made.folder / "README.md").read_text())
                status = "" if proc.returncode == 0 else "  FAIL"
                print(
                    f"{name:<28}{target:<15}{precision:<7}{flash:>8}{ram:>7}{inst:>8}{stack:>8}"
                    f"{ns.group(1) if ns else '-':>9}{dev.group(1) if dev else '?':>11}{status}",
                    flush=True,
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
