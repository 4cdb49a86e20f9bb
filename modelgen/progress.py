"""Progress bars for long work: tqdm, on a terminal only, and only once the work has lasted a while.

``with progress_bar("deriving arm7") as tick: derive(robot, progress=tick)`` — ``tick(done, total)`` moves the
bar.  tqdm shows nothing when standard error is not a terminal (``disable=None``) and nothing before ``delay``
seconds have passed, so short work and piped or logged output stay clean; the bar is removed when done.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager

Tick = Callable[[int, int], None]


@contextmanager
def progress_bar(description: str, enabled: bool = True, delay: float = 2.0) -> Iterator[Tick]:
    """A :data:`Tick` driving a tqdm bar on standard error (see the module docstring)."""
    from tqdm import tqdm

    bar = tqdm(total=1, desc=description, disable=None if enabled else True, delay=delay, leave=False, file=sys.stderr)

    def tick(done: int, total: int) -> None:
        if bar.total != total:
            bar.total = total
        bar.update(done - bar.n)

    try:
        yield tick
    finally:
        bar.close()
