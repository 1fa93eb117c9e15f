"""The envelope figure: the envelope's points (area ∝ weight) over the fitted range (the box of
the cases' α and Mach), the CFD cases, and the suggested cases (numbered in order)."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from tvcaero.design.envelope import Envelope
from tvcaero.design.suggest import Cases, Design
from tvcaero.files import write_atomic

_METADATA = {"Software": None}  # no software stamp: the same inputs give the same bytes


def envelope_figure(
    envelope: Envelope, cases: Cases, path: str | Path, design: Design | None = None
) -> None:
    """Write the figure as PNG to `path`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tvcaero.products.figures import STYLE

    with plt.style.context(str(STYLE)):
        figure, axes = plt.subplots(figsize=(6.4, 4.2))
        size = 400.0 * np.sqrt(envelope.weight / envelope.weight.max())
        axes.scatter(envelope.mach, envelope.alpha_deg, s=size, color="#88CCEE", alpha=0.6,
                     edgecolors="none", label="envelope (area ∝ weight)")  # fmt: skip
        a0, a1 = float(cases.alpha_deg.min()), float(cases.alpha_deg.max())
        m0, m1 = float(cases.mach.min()), float(cases.mach.max())
        axes.add_patch(plt.Rectangle((m0, a0), m1 - m0, a1 - a0, fill=False, ls="--",
                                     color="#555555", label="fitted range"))  # fmt: skip
        axes.plot(cases.mach, cases.alpha_deg, "ko", ms=4, label="CFD cases")
        if design is not None:
            for i, s in enumerate(design.suggestions, 1):
                axes.plot(s.mach, s.alpha_deg, "*", color="#CC3311", ms=12,
                          label="suggested" if i == 1 else None)  # fmt: skip
                axes.annotate(str(i), (s.mach, s.alpha_deg), xytext=(4, 4),
                              textcoords="offset points", color="#CC3311")  # fmt: skip
        outside = float(
            envelope.weight[(envelope.alpha_deg > a1) | (envelope.mach > m1) |
                            (envelope.mach < m0)].sum()
        )  # fmt: skip
        axes.set_title(f"{100 * outside:.1f} % of the envelope outside the fitted range")
        axes.set_xlabel("Mach number")
        axes.set_ylabel("angle of attack α [deg]")
        axes.legend(loc="upper right", fontsize="small")
        buffer = io.BytesIO()
        figure.savefig(buffer, format="png", metadata=_METADATA, bbox_inches="tight")
        plt.close(figure)
    write_atomic(Path(path), buffer.getvalue())
