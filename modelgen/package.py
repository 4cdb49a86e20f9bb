"""What the installed package carries: its version, the templates and the shipped data.

In a wheel, ``templates/`` and the example files are package data under ``modelgen/`` (see
pyproject.toml); in a source checkout (an editable install) they are the top-level folders of the
repository.  Both are read through :mod:`importlib.resources`, never by a path relative to the
current directory.
"""

from __future__ import annotations

import functools
from importlib.resources import files
from importlib.resources.abc import Traversable

import jinja2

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


def read_template_file(name: str) -> str:
    """The text of ``templates/<name>`` (``/``-separated)."""
    node = templates()
    for part in name.split("/"):
        node = node / part
    return node.read_text(encoding="utf-8")


def _load(name: str) -> tuple[str, None, None] | None:
    try:
        return read_template_file(name), None, None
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
