"""Atomic output files: written beside their final path under a temporary name, then renamed into place."""

from __future__ import annotations

import os
import tempfile
import zipfile
from collections.abc import Callable
from pathlib import Path


def make_dirs(folder: Path) -> list[Path]:
    """Create ``folder`` and its missing parents; return those created (outermost first), for :func:`remove_dirs`."""
    missing = []
    for p in [folder, *folder.parents]:
        if p.exists() or p.is_symlink():
            break
        missing.append(p)
    folder.mkdir(parents=True, exist_ok=True)
    return missing[::-1]


def remove_dirs(created: list[Path]) -> None:
    """Remove the folders :func:`make_dirs` created, innermost first, if they are still empty."""
    for p in reversed(created):
        try:
            p.rmdir()
        except OSError:
            break


def atomic_write(path: Path, write: Callable[[str], None]) -> None:
    """Call ``write(tmp)`` on a temporary path beside ``path``, then rename it into place.  On any failure
    (an exception, KeyboardInterrupt) the temporary file and the folders created for it are removed."""
    path = Path(path)
    created = make_dirs(path.parent)
    try:
        if path.is_dir():
            raise IsADirectoryError(21, "Is a directory", str(path))
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    except BaseException:
        remove_dirs(created)
        raise
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would make results private to the writer
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        remove_dirs(created)
        raise


MAX_ZIP_ENTRIES = 100_000  # entries of an .ssp or an FMU


def zip_problem(zf: zipfile.ZipFile, limit: int) -> tuple[str, str, str | None] | None:
    """What is wrong with the entries of an archive, as (field, expected, got), or None: names must be relative
    forward-slash paths without ``..``, drive letters or control characters, unique; entries neither encrypted
    nor compressed other than stored/deflated; at most :data:`MAX_ZIP_ENTRIES` entries and ``limit`` bytes
    unpacked (as declared; :func:`extract_zip` holds the archive to it)."""
    infos = zf.infolist()
    if len(infos) > MAX_ZIP_ENTRIES:
        return "<zip>", f"at most {MAX_ZIP_ENTRIES} entries", str(len(infos))
    seen: set[str] = set()
    for info in infos:
        name = info.filename
        parts = name.split("/")
        if (
            not name
            or "\\" in name
            or ":" in name
            or name.startswith("/")
            or ".." in parts
            or any(ord(ch) < 32 or 127 <= ord(ch) < 160 for ch in name)
        ):
            return name, "a relative entry name (forward slashes; no '..', drive letter or control character)", None
        if name in seen:
            return name, "unique entry names", "twice"
        seen.add(name)
        if info.flag_bits & 0x1:
            return name, "an unencrypted entry", "encrypted"
        if info.compress_type not in (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED):
            return name, "a stored or deflated entry", f"compression method {info.compress_type}"
    total = sum(i.file_size for i in infos)
    if total > limit:
        return "<zip>", f"at most {limit} bytes unpacked", str(total)
    return None


def extract_zip(zf: zipfile.ZipFile, folder: Path) -> None:
    """Extract every entry (checked by :func:`zip_problem` first) into ``folder``, reading at most the declared
    size of each (a larger actual size then fails its CRC check).  Raises ``zipfile.BadZipFile`` for a damaged
    archive (a bad CRC, a size that does not match, a corrupt stream)."""
    import shutil
    import zlib

    for info in zf.infolist():
        target = folder / info.filename
        if info.is_dir():
            target.mkdir(parents=True, exist_ok=True)
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        try:
            with zf.open(info) as src, open(target, "wb") as dst:
                shutil.copyfileobj(src, dst, 1 << 20)
                if src.read(1):  # more data than declared
                    raise zipfile.BadZipFile(f"{info.filename}: more data than its declared size")
        except (EOFError, zlib.error, ValueError, NotImplementedError, RuntimeError) as exc:
            raise zipfile.BadZipFile(f"{info.filename}: {exc}") from None
        if target.stat().st_size != info.file_size:
            raise zipfile.BadZipFile(f"{info.filename}: {target.stat().st_size} bytes, {info.file_size} declared")
