"""A job process that is done leaves its objects to the operating system: a speed device.

When CPython shuts down it runs the garbage collector over every object still tracked (after
clearing ``sys.modules``, and again as it clears the modules). After the steps (run in
Snakemake's own process, workflow/rules/products.smk) those are the objects of pandas, SciPy
(through lmfit) and matplotlib's figures module: about 0.2–0.35 s of CPU spent at exit, after
the last file is written; and Snakemake's, its plugins (pandas through the SLURM plugin) and
pint, about as much.

Premise: objects that :func:`gc.freeze` moved to the permanent generation are ignored by all
later collections, those of the shutdown included ("Freeze all the objects tracked by the
garbage collector; move them to a permanent generation and ignore them in all the future
collections", Python docs, ``gc.freeze``, since 3.7). Nothing is lost: every file the job
writes is written and closed (:func:`tvcaero.files.write_atomic`) and the log is flushed by
:func:`logging.shutdown` at exit before the shutdown's collections; Python never promises
``__del__`` for objects alive at exit. ``tests/test_exitgc.py`` checks that a frozen object is
skipped by the shutdown's collections, in a real interpreter.

Call it only where a process is done: at the end of a job's script (``workflow/scripts/``)
and in the workflow's ``onsuccess`` handler (Snakemake runs it once every job has succeeded,
and not on a run with nothing to do; about 0.3 s of the Snakemake process's exit), never in a
library function: it changes the whole process.
"""

from __future__ import annotations

import gc


def leave_objects_to_exit() -> None:
    """Freeze every object tracked now, so that the interpreter's shutdown skips them."""
    gc.freeze()
