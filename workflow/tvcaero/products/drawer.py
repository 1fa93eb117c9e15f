"""The figure pool: worker processes that draw the figures, started early from a ``forkserver``
that has imported the drawing modules: a speed device.

The figures jobs run in threads of the Snakemake process (``run:`` rules under
``--force-use-threads``), after the reduction and the fit. Importing matplotlib (with
:mod:`tvcaero.products.figures`) costs about as much as drawing, so :func:`start_pool` starts the
pool before the jobs run (the workflow's ``onstart``), in a thread so that the jobs need not wait
for it: the forkserver, a new interpreter, imports :mod:`tvcaero.products.figures` while the
Snakemake process reduces and fits, and the workers forked from it have the modules at once.
A pool forked from the Snakemake process itself could copy a lock another of its threads holds
(the jobs' threads, Snakemake's own); the forkserver is a single-threaded process of its own,
started by fork and exec (safe from any thread).

A worker that starts prepares ``__main__`` as its parent's (:mod:`multiprocessing.spawn`):
nothing to do for ``python -m snakemake`` (a package's ``__main__``), but the console script
``snakemake``, a file, would be run again in every worker, importing ``snakemake.cli`` (about
1 s). The forkserver is asked to preload ``__main__`` so that its workers skip it, but Python
(3.11 to 3.13) does not pass it the path (``forkserver.ensure_running`` keeps the key
``main_path`` of data that names it ``init_main_from_path``); so the pool's preload also lists
the modules ``__main__`` imported, which makes the workers' run of it cheap (for the modules
the forkserver finds: it starts with the path of a new interpreter, not its parent's).
``tests/test_drawer.py`` checks the figures' bytes, that the workers have the figures module
before their first task, and what a worker costs under the console script.

Without a started pool (a step called from Python, a job in a process of its own),
:func:`figure_pool` starts one for the block.
"""

from __future__ import annotations

import multiprocessing
import sys
import threading
from collections.abc import Iterator, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from tvcaero.products.names import COSTLIEST_FIRST

if TYPE_CHECKING:
    import pandas as pd

    from tvcaero.fit.comparison import LooErrors
    from tvcaero.fit.view import FittedView

#: The modules the figures' workers import before their first task.
PRELOAD = ("tvcaero.products.figures",)

#: The started pool (:func:`start_pool`), once a thread of its own has started it.
_started: Future[ProcessPoolExecutor] | None = None
_lock = threading.Lock()


def _preload() -> list[str]:
    """The forkserver's preload: ``__main__``, :data:`PRELOAD`, and where ``__main__`` is a file
    (a console script) the modules of what it holds, which it imported (the module's
    docstring)."""
    main = sys.modules.get("__main__")
    modules = ["__main__", *PRELOAD]
    if main is not None and getattr(main, "__spec__", None) is None:
        held = {_module_of(v) for k, v in vars(main).items() if not k.startswith("__")}
        modules += sorted(held - {None, "builtins", "__main__"})
    return modules


def _module_of(value: object) -> str | None:
    """The module `value` is, or the module it was defined in."""
    if isinstance(value, type(sys)):
        return value.__name__
    module = getattr(value, "__module__", None)
    return module if isinstance(module, str) else None


def _new_pool(processes: int) -> ProcessPoolExecutor:
    """A pool of `processes` workers from a forkserver preloaded with :data:`PRELOAD`, each
    started now (a pool without ``fork`` starts a worker only when a task waits)."""
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(_preload())
    pool = ProcessPoolExecutor(processes, mp_context=context)
    for _ in range(processes):
        pool.submit(int)
    return pool


def start_pool(processes: int) -> None:
    """Start the process's figure pool of `processes` workers, once (more than one process
    and ``forkserver`` available; else the figures are drawn in the job's own thread), in a
    thread of its own, and return at once: a worker's start waits until the forkserver has
    imported :data:`PRELOAD` (about 1 s), which would otherwise delay the first job."""
    global _started
    if processes <= 1 or "forkserver" not in multiprocessing.get_all_start_methods():
        return
    with _lock:
        if _started is None:
            _started = Future()
            threading.Thread(
                target=_start, args=(_started, processes), name="figure pool start", daemon=True
            ).start()


def _start(started: Future[ProcessPoolExecutor], processes: int) -> None:
    """Start the pool of `processes` workers into `started` (or the error that stopped it)."""
    try:
        started.set_result(_new_pool(processes))
    except BaseException as e:
        started.set_exception(e)


def stop_pool() -> None:
    """Shut the process's figure pool down (its workers and forkserver end), once it has
    started."""
    global _started
    with _lock:
        started, _started = _started, None
    if started is not None:
        started.result().shutdown()


@contextmanager
def figure_pool(processes: int) -> Iterator[Executor | None]:
    """The pool the block draws in: the started one (:func:`start_pool`), else a pool of up to
    `processes` workers for the block, or None (draw in this thread) for one process."""
    with _lock:
        started = _started
    if started is not None:
        yield started.result()
    elif processes <= 1 or "forkserver" not in multiprocessing.get_all_start_methods():
        yield None
    else:
        with _new_pool(processes) as pool:
            yield pool


def draw(
    names: Sequence[str],
    view: FittedView,
    cases: pd.DataFrame,
    histories: dict[str, dict[str, dict]],
    loo: LooErrors | None,
    directory: str | Path,
    style: str | Path,
    pool: Executor | None,
) -> None:
    """Draw the figures `names` of :func:`tvcaero.products.figures.drawings` (of the fitted model
    `view`, the `cases`, the `histories` and the leave-one-out errors `loo`) into `directory`, each
    by a worker of `pool` (the costliest first), or in this thread without one. A worker builds
    its figure's drawing itself, so that this process never imports matplotlib."""
    todo = sorted(names, key=COSTLIEST_FIRST.index)
    arguments = (view, cases, histories, loo, str(directory), str(style))
    if pool is None:
        for name in todo:
            _draw_named(name, *arguments)
    else:
        list(pool.map(_draw_named, todo, *([value] * len(todo) for value in arguments)))


def _draw_named(name: str, view, cases, histories, loo, directory: str, style: str) -> None:
    """Draw the figure `name` of :func:`tvcaero.products.figures.drawings` (in a worker)."""
    from tvcaero.products import figures

    (drawing,) = (d for d in figures.drawings(view, cases, histories, loo) if d.name == name)
    figures.write_drawings([drawing], directory, style)
