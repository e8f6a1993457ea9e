"""A progress bar with the remaining time on stderr, shown only when stderr is a terminal (a log
or a test gets no bar lines)."""
from __future__ import annotations

import contextlib
import sys


class _Silent:
    def update(self, n=1):
        pass


@contextlib.contextmanager
def progress(total: int, what: str):
    if not sys.stderr.isatty():
        yield _Silent()
        return
    from tqdm import tqdm

    with tqdm(total=total, desc=f"raycode.report: {what}", unit=what.rstrip("s") or "step", file=sys.stderr,
              leave=False, dynamic_ncols=True) as bar:
        yield bar
