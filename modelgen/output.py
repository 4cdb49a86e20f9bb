"""Output folders: built beside their place, then renamed over it — and only over a folder modelgen wrote.

``modelgen generate``, ``generate-teleop`` and ``export`` write a whole folder.  They build it in a
temporary sibling and rename it into place at the end (nothing half-written is left), replacing what
was there only if that is empty or an earlier output of modelgen (it holds modelgen's
``manifest.json``).  Any other folder — a project, a home directory given to ``--out`` by mistake —
is refused before anything is built, and nothing in it is touched.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

from .errors import InputError

MANIFEST = "manifest.json"
GENERATOR = "teleop-fmi modelgen"


class OutputFolderError(InputError):
    """The output folder exists and is not one modelgen may replace (see :class:`InputError`)."""


def written_by_modelgen(folder: Path) -> bool:
    """True if ``folder`` holds a manifest.json that modelgen wrote."""
    try:
        manifest = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(manifest, dict) and str(manifest.get("generator", "")).startswith(GENERATOR)


def check_output_folder(out: str | Path, option: str = "--out") -> Path:
    """``out`` as a Path if modelgen may write it: absent, an empty folder or an earlier output."""
    out = Path(out)
    if not out.exists():
        return out
    if not out.is_dir():
        raise OutputFolderError(str(out), option, "a folder to write", "a file")
    if any(out.iterdir()) and not written_by_modelgen(out):
        raise OutputFolderError(
            str(out),
            option,
            f"a new or empty folder, or one modelgen wrote (with its {MANIFEST}); it holds other files, left untouched",
        )
    return out


def staging_folder(out: Path) -> Path:
    """A new temporary folder beside ``out`` (same file system, so the final rename is atomic)."""
    parent = out.resolve().parent
    parent.mkdir(parents=True, exist_ok=True)
    return Path(tempfile.mkdtemp(prefix=f".{out.resolve().name}.", dir=parent))


def replace_folder(staged: Path, out: Path, option: str = "--out") -> None:
    """Move the finished ``staged`` folder to ``out``, replacing an earlier output there (checked again)."""
    check_output_folder(out, option)
    staged.chmod(0o755)
    if out.exists():
        shutil.rmtree(out)
    staged.rename(out)
