"""What the installed package carries: its version, the templates and the shipped data.

In a wheel, ``templates/`` and the example files are package data under ``modelgen/`` (see
pyproject.toml); in a source checkout (an editable install) they are the top-level folders of the
repository.  Both are read through :mod:`importlib.resources`, never by a path relative to the
current directory.
"""

from __future__ import annotations

import functools
import shutil
import tempfile
from importlib.resources import files
from importlib.resources.abc import Traversable
from pathlib import Path

import jinja2

from .errors import InputError

__version__ = "0.1.0"


def _packaged_or_checkout(name: str) -> Traversable:
    """``modelgen/<name>`` of an installed wheel, else ``<name>`` beside the package in a checkout."""
    packaged = files("modelgen") / name
    if packaged.is_dir():
        return packaged
    checkout = files("modelgen") / ".." / name  # the repository root in a source checkout
    if checkout.is_dir():
        return checkout
    raise FileNotFoundError(f"modelgen: the package data folder {name!r} is missing (a broken installation?)")


def templates() -> Traversable:
    """The ``templates/`` folder: Jinja2 templates and the verbatim C files (FMI layer, runtime)."""
    return _packaged_or_checkout("templates")


def examples() -> Traversable:
    """The ``examples/`` folder: robots, systems (scenarios) and the default operator table."""
    return _packaged_or_checkout("examples")


def default_operator_table() -> Traversable:
    """``examples/operator/push_release.csv``: the force table of ``teleop_operator_csv`` by default."""
    return examples() / "operator" / "push_release.csv"


def list_examples() -> list[str]:
    """The shipped example files, as paths relative to ``examples/`` (sorted)."""
    found = []

    def walk(node: Traversable, prefix: str) -> None:
        for child in sorted(node.iterdir(), key=lambda c: c.name):
            if child.is_dir():
                walk(child, f"{prefix}{child.name}/")
            elif not child.name.startswith("."):
                found.append(f"{prefix}{child.name}")

    walk(examples(), "examples/")
    return found


def copy_examples(dest: str | Path) -> Path:
    """Copy the shipped ``examples/`` into ``dest/examples`` (which must not exist yet); return that folder.

    Written to a temporary sibling and renamed, so a failure leaves nothing behind.
    """
    target = Path(dest) / "examples"
    if target.exists():
        raise InputError(str(target), "<folder>", "a folder that does not exist yet (nothing is overwritten)")
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".examples.", dir=target.parent))
    try:
        root = examples()
        for rel in list_examples():
            node = root
            for part in rel.split("/")[1:]:
                node = node / part
            out = tmp.joinpath(*rel.split("/")[1:])
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_bytes(node.read_bytes())
        tmp.rename(target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return target


def read_template_file(name: str) -> str:
    """The text of ``templates/<name>`` (``/``-separated)."""
    node = templates()
    for part in name.split("/"):
        node = node / part
    return node.read_text(encoding="utf-8")


def _load(name: str) -> tuple[str, str, None] | None:
    try:
        return read_template_file(name), f"templates/{name}", None
    except (FileNotFoundError, NotADirectoryError):
        return None


@functools.cache
def environment() -> jinja2.Environment:
    """Jinja2 environment over ``templates/`` (strict: an undefined name is an error); one per process."""
    return jinja2.Environment(
        loader=jinja2.FunctionLoader(_load),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        autoescape=False,
    )
