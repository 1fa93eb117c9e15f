"""tvcaero.workarounds.exitgc: the interpreter's shutdown skips the objects frozen at the end of a
job.

The premise of the device, checked in a real interpreter: an object kept alive until exit in a
reference cycle, whose ``__del__`` writes a line, is collected at shutdown (the line appears)
unless :func:`~tvcaero.workarounds.exitgc.leave_objects_to_exit` ran (it does not). If a Python
version collects frozen objects at shutdown, the second run prints the line and the test fails (and
the device saves nothing there)."""

from __future__ import annotations

import subprocess
import sys

_PROGRAM = """
import os, sys
from tvcaero.workarounds.exitgc import leave_objects_to_exit
class Marker:
    def __del__(self):
        os.write(1, b"collected at shutdown")
keep = Marker()
keep.cycle = keep  # freed only by the garbage collector
if sys.argv[1] == "freeze":
    leave_objects_to_exit()
"""


def _exit_output(mode: str) -> str:
    command = [sys.executable, "-c", _PROGRAM, mode]
    return subprocess.run(command, check=True, capture_output=True, text=True).stdout


def test_shutdown_collects_a_cycle_but_skips_it_once_frozen():
    assert _exit_output("keep") == "collected at shutdown"
    assert _exit_output("freeze") == ""
