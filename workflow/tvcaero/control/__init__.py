"""Thrust-vector control of the vehicle on the fitted aerodynamic model (issue 14).

- :mod:`.linear`: the pitch-plane linear model at a flight condition (derivatives from
  :class:`~tvcaero.model.evaluator.AeroModel`), its short-period frequency, damping, time to double;
- :mod:`.design`: a PID attitude controller per schedule point, gains by LQR (the Python
  Control Systems Library, ``control``), gain and phase margins on the full linear model;
- :mod:`.fcs`: the controller as JSBSim flight-control components generated from the gain
  schedule, and the Monte Carlo's wind (log-law shear, 1-cosine gust);
- :mod:`.flight`: the closed-loop flight in JSBSim off the launch rail, the gimbal commanded
  through the export's actuator channel, the outcomes a flight review asks for;
- :mod:`.closed_loop`, :mod:`.montecarlo`, :mod:`.statistics`: the example's three flights,
  the Monte Carlo (chunks, gather, ``tvcaero montecarlo``) and its statistics.

Needs the optional extra ``[tvc]`` (``control``, ``jsbsim`` and ``tqdm``).
"""

import os
import tempfile

from tvcaero.errors import TvcaeroError

INSTALL_HINT = "pip install -e '.[tvc]'"


class MissingExtraError(TvcaeroError):
    """jsbsim or control is not installed."""


def require_extra() -> None:
    """Raise :class:`MissingExtraError` naming the install command when the extra is missing."""
    for module in ("jsbsim", "control", "tqdm"):
        try:
            __import__(module)
        except ImportError:
            raise MissingExtraError(f"{module} is not installed: {INSTALL_HINT}") from None


#: A memory-backed file system (Linux's tmpfs) for the Monte Carlo's flight folders.
MEMORY_TMPDIR = "/dev/shm"


def flight_tmpdir() -> str:
    """The ``$TMPDIR`` of the Monte Carlo's jobs (``snakemake montecarlo``'s chunk rule): the
    environment's ``$TMPDIR`` where it is set (the user's choice), else :data:`MEMORY_TMPDIR`
    where it is a writable folder, else the system's temporary folder. Each flight writes its
    JSBSim root (four files) into a folder of its own there and removes it: on this project's
    ext4 disk the removal blocks about 15 ms a flight and the cycle costs about 1.4 ms of CPU,
    on tmpfs 1 ms and 0.4 ms, for a flight of about 90 ms of CPU."""
    memory = os.path.isdir(MEMORY_TMPDIR) and os.access(MEMORY_TMPDIR, os.W_OK | os.X_OK)
    if memory and not os.environ.get("TMPDIR"):
        return MEMORY_TMPDIR
    return tempfile.gettempdir()
