"""The arithmetic fingerprint of a machine: whether it computes the fits' floating-point
operations to the same last bit as the machine that wrote the committed fits/.

The same library versions give byte-identical fits on one machine, but not on every machine:
NumPy picks its vectorised exp, log, sin and power by the CPU (AVX2 or AVX-512 code paths,
which round differently in the last bit), and OpenBLAS picks its kernels by the CPU (their
order of summation differs). So the golden test of fits/ compares bytes only where this
fingerprint, computed on fixed inputs through those same paths, equals the one recorded with
the committed fits (``tests/data/fits_platform.json``); elsewhere the test that compares
numbers to a tolerance decides.

Run ``python tests/platform_fingerprint.py`` after committing fits/ made on this machine to
record it.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

RECORD = Path(__file__).parent / "data" / "fits_platform.json"


def fingerprint() -> str:
    """SHA-256 of NumPy's exp, log, sin, cos, sqrt and power over 4,096 fixed values and of an
    SVD, a pseudo-inverse, a least-squares solve and a matrix product of fixed 18×4 and
    200×4 matrices (the shapes of the fits and of their bootstrap refits)."""
    rng = np.random.default_rng(20)
    x = rng.uniform(0.01, 3.0, 4096)
    parts = [np.exp(x), np.log(x), np.sin(x), np.cos(x), np.sqrt(x), x**0.37]
    for rows in (18, 200):
        a = rng.normal(size=(rows, 4))
        parts += [
            np.linalg.svd(a, compute_uv=False),
            np.linalg.pinv(a),
            np.linalg.lstsq(a, x[:rows], rcond=None)[0],
            a.T @ a,
        ]
    digest = hashlib.sha256()
    for part in parts:
        digest.update(np.ascontiguousarray(part, dtype=np.float64).tobytes())
    return digest.hexdigest()


def recorded() -> str | None:
    """The fingerprint recorded with the committed fits/, or None where the machine that wrote
    them is not recorded (then no machine's bytes are compared)."""
    return json.loads(RECORD.read_text())["fingerprint"]


if __name__ == "__main__":
    record = {
        "fingerprint": fingerprint(),
        "numpy": np.__version__,
        "note": "the machine that wrote the committed fits/ (tests/platform_fingerprint.py)",
    }
    RECORD.write_text(json.dumps(record, indent=2) + "\n")
    print(f"{RECORD}: {record['fingerprint']}")
