"""The products job's figures drawn by a process forked when the job starts: a speed device.

The products job imports pandas, lmfit (with SciPy) and matplotlib, and its imports cost more
than its fits. The fits need lmfit, the figures matplotlib, and neither needs the other
(:mod:`tvcaero.products.figures` imports no lmfit: :mod:`tvcaero.fit.fitting` imports it in its fit
function). So :func:`figure_drawer` forks one process as the job starts, which imports the
drawing modules while this process reduces the cases, imports lmfit and fits; once the fit
is done, the drawer draws the figures (in its own pool,
:func:`tvcaero.products.figures.figure_pool`) from the fitted document it is handed. On two cores
the matplotlib import then costs no wall time (bench/bench_workflow.py).

Premise: forked before anything imports matplotlib, the job's process never imports it, and
the figures are the bytes drawn in one process. ``tests/test_drawer.py`` checks both, in a new
interpreter, and that importing :mod:`tvcaero.products.figures` leaves lmfit out.
"""

from __future__ import annotations

import importlib
import multiprocessing
from collections.abc import Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd

    from tvcaero.fit.comparison import Comparison
    from tvcaero.fit.view import FittedView


class FigureDrawer:
    """Draws the figures of :func:`tvcaero.products.figures.write_figures` in a forked process
    (`pool`, of one worker) or, without a pool, in this one."""

    def __init__(self, pool: Executor | None, processes: int) -> None:
        self.pool = pool
        self.processes = processes

    def draw(
        self,
        view: FittedView,
        cases: pd.DataFrame,
        histories: dict[str, dict[str, dict]],
        directory: str | Path,
        style: str | Path,
        comparison: list[Comparison] | None = None,
    ) -> list[Path]:
        """The figures of the fitted model `view`, `cases` and the model `comparison` written into
        `directory` (their paths)."""
        arguments = (view, cases, histories, directory, style, self.processes, comparison)
        if self.pool is None:
            return draw_figures(*arguments)
        return self.pool.submit(draw_figures, *arguments).result()


def draw_figures(
    view: FittedView,
    cases: pd.DataFrame,
    histories: dict[str, dict[str, dict]],
    directory: str | Path,
    style: str | Path,
    processes: int,
    comparison: list[Comparison] | None = None,
) -> list[Path]:
    """:func:`tvcaero.products.figures.write_figures` in up to `processes` processes."""
    from tvcaero.products import figures

    with figures.figure_pool(processes) as pool:
        return figures.write_figures(
            view, cases, histories, directory, style, pool, comparison=comparison
        )


@contextmanager
def figure_drawer(processes: int) -> Iterator[FigureDrawer]:
    """A :class:`FigureDrawer` for the block: with more than one process (and ``fork``), a
    process forked now that imports :mod:`tvcaero.products.figures` at once; else this process."""
    if processes <= 1 or "fork" not in multiprocessing.get_all_start_methods():
        yield FigureDrawer(None, processes)
        return
    context = multiprocessing.get_context("fork")
    with ProcessPoolExecutor(
        1,
        mp_context=context,
        initializer=importlib.import_module,
        initargs=("tvcaero.products.figures",),
    ) as pool:
        pool.submit(int)  # starts the process (and its imports) now, not at the first figure
        yield FigureDrawer(pool, processes)
