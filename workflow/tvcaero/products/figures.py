"""The paper's Figures 5–8 from the coefficients document and the per-case table.

Each figure is drawn from the fitted models as consumers read them (``coefficients.json``)
with the CFD cases as markers, and saved as PNG and PDF (TrueType fonts embedded, set in
``tvcaero.mplstyle``) without dates or software stamps, so the same inputs give the same bytes.
Legends sit outside the axes, so no data can fall under them, and every α or Mach series has a
colour and marker fixed by its value (:func:`series_style`).
"""

from __future__ import annotations

import io
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.legend_handler import HandlerTuple
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator

from tvcaero.aero.models import resolve
from tvcaero.files import package_data, write_atomic
from tvcaero.fit.fitting import evaluate
from tvcaero.fit.uncertainty import band, prediction_band
from tvcaero.fit.view import FittedCoefficient, FittedView
from tvcaero.products.names import COSTLIEST_FIRST, FIGURE_FORMATS
from tvcaero.workarounds.pdffonts import layout_tables_dropped

if TYPE_CHECKING:
    from tvcaero.fit.comparison import LooErrors

STYLE = package_data("tvcaero.mplstyle")
_LABELS = {
    "CL": r"Lift coefficient $C_L$",
    "CD": r"Drag coefficient $C_D$",
    "CM": r"Pitching-moment coefficient $C_M$ (restoring +)",
}
_MACH_LABEL = r"Freestream Mach number $M_\infty$"
_ALPHA_LABEL = r"Angle of attack $\alpha$ [deg]"
_METADATA = {
    "png": {"Software": None},
    "pdf": {"Creator": None, "Producer": None, "CreationDate": None},
}
#: The columns of the case records the figures read.
_CASE_COLUMNS = ["case", "alpha_deg", "mach", "CL", "CD", "CM", "converged"]


@dataclass(frozen=True)
class Drawing:
    """One figure to draw: its name (:data:`~tvcaero.products.names.FIGURES`) and the module-level
    function and arguments that build it, all picklable, so that a pool's worker can be handed
    it."""

    name: str
    build: Callable[..., plt.Figure]
    arguments: tuple

    def draw(self) -> plt.Figure:
        return self.build(*self.arguments)


def drawings(
    view: FittedView,
    cases: pd.DataFrame,
    histories: dict[str, dict[str, dict]],
    loo: LooErrors | None = None,
) -> list[Drawing]:
    """Figures 5–8 of the fitted model (`view`, :class:`tvcaero.fit.view.FittedView`) with the
    `cases` (the case records) as markers, and the convergence figure of `histories` (case →
    quantity → window statistics) when some case has report-file histories, and with the model
    comparison's leave-one-out errors (`loo`, :func:`tvcaero.fit.fitting.loo_errors`, cases in the
    order of `cases`) their figure, in :data:`~tvcaero.products.names.FIGURES` order."""
    fitted = view.coefficients
    params = {n: c.values for n, c in fitted.items()}
    models = {n: c.model for n, c in fitted.items()}
    mach_range, alpha_range = view.mach_range, view.alpha_range
    cases = cases[_CASE_COLUMNS].reset_index(drop=True)
    failed = set(cases.loc[~cases["converged"], "case"])
    limit = view.max_relative_drift
    data = view.data_label
    found = [
        Drawing("fig5_lift_vs_mach", _versus_mach, ("CL", fitted["CL"], cases, mach_range, data)),
        Drawing("fig6_moment_vs_mach", _versus_mach, ("CM", fitted["CM"], cases, mach_range, data)),
        Drawing(
            "fig7_drag_vs_alpha",
            _drag_versus_alpha,
            (fitted["CD"], cases, alpha_range, data),
        ),
        Drawing(
            "fig8_lift_moment_surfaces",
            _surfaces,
            (params, cases, mach_range, alpha_range, models, data),
        ),
        loo_drawing(loo),
        convergence_drawing(histories, failed, limit),
    ]
    return [drawing for drawing in found if drawing is not None]


#: The legend texts of the shaded bands of Figs 5–7: the estimation uncertainty of the curve
#: and the prediction uncertainty of a new case.
BAND_LABEL = "95 % confidence band of the fitted curve"
PREDICTION_LABEL = "95 % prediction band of a new CFD case"


def _shade_band(axes, spec, fitted, x, color: str, **independent) -> list[tuple[Any, str]]:
    """Shade the pointwise 95 % confidence band of the fitted curve over `x` (f ± t_95·s_est,
    :func:`tvcaero.fit.uncertainty.band`) and, lighter and dotted-edged, the 95 % prediction band
    of a new CFD case (:func:`tvcaero.fit.uncertainty.prediction_band`); their legend entries.
    Neither without an ensemble and a prediction block (a file before schema 1.4.0)."""
    if fitted.sets is None or fitted.prediction is None:
        return []
    low, high = prediction_band(spec, fitted.sets, fitted.values, independent,
                                fitted.prediction)  # fmt: skip
    axes.fill_between(x, low, high, color=color, alpha=0.12, linewidth=0, zorder=0)
    axes.plot(x, low, color=color, linewidth=0.5, linestyle=":", zorder=0)
    axes.plot(x, high, color=color, linewidth=0.5, linestyle=":", zorder=0)
    low, high = band(spec, fitted.sets, fitted.values, independent, fitted.prediction.t_95)
    axes.fill_between(x, low, high, color=color, alpha=0.35, linewidth=0, zorder=0)
    return [
        (Patch(color="0.5", alpha=0.5, linewidth=0), BAND_LABEL),
        ((Patch(color="0.5", alpha=0.18, linewidth=0),), PREDICTION_LABEL),
    ]


def write_figures(
    view: FittedView,
    cases: pd.DataFrame,
    histories: dict[str, dict[str, dict]],
    directory: str | Path,
    style: str | Path = STYLE,
    pool: Executor | None = None,
    loo: LooErrors | None = None,
) -> list[Path]:
    """Draw the figures of :func:`drawings` into `directory` (:func:`write_drawings`); the
    paths written, in :data:`~tvcaero.products.names.FIGURES` order."""
    return write_drawings(drawings(view, cases, histories, loo), directory, style, pool)


def write_drawings(
    todo: Sequence[Drawing],
    directory: str | Path,
    style: str | Path = STYLE,
    pool: Executor | None = None,
) -> list[Path]:
    """Draw the figures `todo` and write each as PNG and PDF into `directory`; the paths
    written, in the order of `todo`.

    Drawing is most of the pipeline's work after the imports, and the figures do not depend on
    each other, so with a `pool` (:func:`tvcaero.products.drawer.figure_pool`) they are drawn in its
    processes, the costliest first so that the workers finish together. The bytes written are
    the same either way.
    """
    tasks = [(drawing, Path(directory), str(style)) for drawing in todo]
    tasks.sort(key=lambda task: COSTLIEST_FIRST.index(task[0].name))
    if pool is None:
        for task in tasks:
            _draw(*task)
    elif tasks:
        list(pool.map(_draw, *zip(*tasks, strict=True)))
    return [Path(directory) / f"{d.name}.{ext}" for d in todo for ext in FIGURE_FORMATS]


def _draw(drawing: Drawing, directory: Path, style: str) -> None:
    """Build one figure and write it in every format."""
    with plt.style.context(style):
        figure = drawing.draw()
        # Lay out once and keep that layout and its tight bounding box for every format
        # (savefig would lay out and draw the figure twice per format).
        figure.draw_without_rendering()
        figure.set_layout_engine("none")
        bbox = figure.get_tightbbox().padded(plt.rcParams["savefig.pad_inches"])
        for ext in FIGURE_FORMATS:
            buffer = io.BytesIO()
            with (
                layout_tables_dropped()
            ):  # the PDFs' fonts without them (tvcaero.workarounds.pdffonts)
                figure.savefig(buffer, format=ext, metadata=_METADATA[ext], bbox_inches=bbox)
            write_atomic(directory / f"{drawing.name}.{ext}", buffer.getvalue())
        plt.close(figure)


#: Colours of the α and Mach series: Paul Tol's "muted" scheme without its three pale colours,
#: and his "bright" blue (P. Tol, *Colour schemes*, SRON/EPS/TN/09-002, 2021). Each has a
#: contrast ratio of at least 3:1 against the white background, the minimum of WCAG 2.1 for
#: graphical objects (Success Criterion 1.4.11).
SERIES_COLORS = ("#332288", "#117733", "#CC6677", "#882255", "#999933", "#AA4499", "#4477AA")
#: Markers of the series; 5 and 7 are coprime, so a colour and marker pair repeats only every
#: 35 steps of :func:`series_style`.
SERIES_MARKERS = ("o", "s", "^", "D", "v")
MACH_STEP = 0.025
ALPHA_STEP = 0.25  # deg


def series_style(value: float, step: float) -> tuple[str, str]:
    """The colour and marker of the series at `value` (an α with :data:`ALPHA_STEP`, a Mach
    number with :data:`MACH_STEP`), fixed by the value alone, so that a series keeps its look
    when cases at other values are added: step k = round(value/step) takes colour k mod 7 and
    marker k mod 5, so neighbouring steps differ in both."""
    k = round(value / step)
    return SERIES_COLORS[k % len(SERIES_COLORS)], SERIES_MARKERS[k % len(SERIES_MARKERS)]


def _legend_outside(axes, entries: list[tuple[Any, str]], title: str | None = None) -> None:
    """The legend of `entries` (handle, label) right of the axes, where no data can be under
    it; a tuple handle draws its artists on top of each other (line and markers)."""
    handles, labels = zip(*entries, strict=True)
    axes.legend(
        handles,
        labels,
        title=title,
        loc="upper left",
        bbox_to_anchor=(1.02, 1.0),
        borderaxespad=0.0,
        fontsize=8,
        title_fontsize=8,
        alignment="left",
        handler_map={tuple: HandlerTuple(ndivide=1)},
    )


def _versus_mach(
    name: str, fitted: FittedCoefficient, cases: pd.DataFrame, mach_range, data: str
) -> plt.Figure:
    """Figs 5 and 6: the model against Mach at every non-zero α of the cases, with the CFD
    (called `data`, :attr:`tvcaero.fit.view.FittedView.data_label`) and the 95 % band of the
    model's ensemble shaded."""
    figure, axes = plt.subplots()
    spec = fitted.spec
    mach = np.linspace(*mach_range, 200)
    alphas = _at_most(sorted(a for a in cases["alpha_deg"].unique() if a != 0), 6)
    entries, shaded = [], []
    for alpha in alphas:
        color, marker = series_style(alpha, ALPHA_STEP)
        at = {"alpha": np.full_like(mach, alpha), "mach": mach}
        shaded = _shade_band(axes, spec, fitted, mach, color, **at)
        (line,) = axes.plot(mach, evaluate(spec, fitted.values, alpha, mach), color=color)
        at_alpha = cases[cases["alpha_deg"] == alpha]
        (points,) = axes.plot(
            at_alpha["mach"],
            at_alpha[name],
            marker,
            color=color,
            mfc="none",
            linestyle="none",
            label=rf"{data}, $\alpha$ = {alpha:g}°",
        )
        entries.append(((line, points), rf"$\alpha$ = {alpha:g}°"))
    entries += shaded
    entries += _mark_unconverged(axes, cases[cases["alpha_deg"] != 0], "mach", name)
    axes.set_xlabel(_MACH_LABEL)
    axes.set_ylabel(_LABELS[name])
    what = "Lift" if name == "CL" else "Pitching-moment"
    axes.set_title(
        f"{what} coefficient against Mach number: model ({spec.equation}) and {data}",
        fontsize=9,
    )
    _legend_outside(axes, entries, title=f"model: lines\n{data}: markers")
    return figure


def _drag_versus_alpha(
    fitted: FittedCoefficient, cases: pd.DataFrame, alpha_range, data: str
) -> plt.Figure:
    """Fig 7: C_D against α, with the CFD (called `data`) at every Mach and the 95 % band of
    the model's ensemble shaded; a model with a Mach term is drawn at the middle of the fitted
    Mach range."""
    figure, axes = plt.subplots()
    spec = fitted.spec
    alpha = np.linspace(*alpha_range, 100)
    middle = 0.5 * (cases["mach"].min() + cases["mach"].max())
    at = 0.0 if spec.independent == ("alpha",) else middle
    mach = np.full_like(alpha, at)
    shaded = _shade_band(axes, spec, fitted, alpha, "black", alpha=alpha, mach=mach)
    (model,) = axes.plot(alpha, evaluate(spec, fitted.values, alpha, at), color="black")
    entries = [(model, "model (all Mach)" if at == 0.0 else f"model at M = {middle:g}"), *shaded]
    for mach in _at_most(sorted(cases["mach"].unique()), 8):
        color, marker = series_style(mach, MACH_STEP)
        at_mach = cases[cases["mach"] == mach]
        (points,) = axes.plot(
            at_mach["alpha_deg"],
            at_mach["CD"],
            marker,
            color=color,
            mfc="none",
            linestyle="none",
            label=f"{data}, M = {mach:g}",
        )
        entries.append((points, points.get_label()))
    entries += _mark_unconverged(axes, cases, "alpha_deg", "CD")
    axes.set_xlabel(_ALPHA_LABEL)
    axes.set_ylabel(_LABELS["CD"])
    axes.set_title(
        f"Drag coefficient against angle of attack: model ({spec.equation}) and {data}",
        fontsize=9,
    )
    _legend_outside(axes, entries)
    return figure


def _at_most(values: list, count: int) -> list:
    """`values` if there are at most `count`, else `count` of them evenly spread (both ends
    kept), so that a sweep of many cases still gives a readable figure."""
    if len(values) <= count:
        return values
    return [values[round(i)] for i in np.linspace(0, len(values) - 1, count)]


def _mark_unconverged(axes, cases: pd.DataFrame, x: str, y: str) -> list[tuple[Any, str]]:
    """Cross out the cases kept although they failed the convergence check; the legend entry
    of the crosses, if there are any."""
    flagged = cases[~cases["converged"]]
    if not len(flagged):
        return []
    (crosses,) = axes.plot(flagged[x], flagged[y], "x", color="tab:red", markersize=9)
    return [(crosses, "not converged (kept)")]


#: The convergence figure shows at most this many cases, those with the largest drifts.
CONVERGENCE_CASES_SHOWN = 40


def convergence_drawing(
    histories: dict[str, dict[str, dict]], failed: set[str], limit: float
) -> Drawing | None:
    """The convergence figure of `histories` (case → quantity → window statistics; `failed`:
    the cases that failed the drift `limit`), or None when no case has histories: a sweep of
    many cases shows the :data:`CONVERGENCE_CASES_SHOWN` with the largest drifts (every failed
    case first), so that the figure stays readable and quick to draw."""
    drifts = {
        case: max(stat["drift"] for stat in quantities.values())
        for case, quantities in sorted(histories.items())
        if quantities
    }
    if not drifts:
        return None
    shown = sorted(drifts, key=lambda case: (-drifts[case], case))[:CONVERGENCE_CASES_SHOWN]
    arguments = ({case: histories[case] for case in shown}, drifts, failed, limit)
    return Drawing("convergence", _convergence, arguments)


def _convergence(
    shown: dict[str, dict[str, dict]], drifts: dict[str, float], failed: set[str], limit: float
) -> plt.Figure:
    """Left: the report-file histories of the `shown` cases (largest drift first) over their
    windows, as deviation from the window mean relative to that mean. Right: each shown case's
    largest drift against the limit; `drifts` is that of every case with histories."""
    figure, (history_axes, drift_axes) = plt.subplots(
        1, 2, figsize=(11.0, 4.6), gridspec_kw={"width_ratios": [1.6, 1.0]}, layout="constrained"
    )  # constrained: room for the case names between the panels
    _histories_panel(history_axes, shown, failed, len(drifts))
    cases = list(shown)
    drift_axes.barh(
        cases,
        [max(drifts[n], 1e-12) for n in cases],
        color=["tab:red" if n in failed else "tab:green" for n in cases],
    )
    drift_axes.axvline(limit, color="black", linestyle="--", label=f"limit {limit:g}")
    drift_axes.set_xscale("log")
    drift_axes.tick_params(axis="y", labelsize=6)
    drift_axes.invert_yaxis()
    drift_axes.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
    drift_axes.set_xlabel("largest drift of the window mean (relative)")
    drift_axes.set_title(
        f"Convergence check per case ({len(failed & set(drifts))} of {len(drifts)} failed, in red)",
        fontsize=9,
    )
    return figure


def _histories_panel(axes, shown: dict[str, dict[str, dict]], failed: set[str], total: int):
    """Each quantity's history of every shown case (of `total` with histories), failed in red."""
    for case in sorted(shown):
        bad = case in failed
        for _, stat in sorted(shown[case].items()):
            values = np.asarray(stat["history"])
            steps = np.linspace(stat["first"], stat["last"], len(values)) - stat["last"]
            axes.plot(
                steps,
                (values - stat["mean"]) / (abs(stat["mean"]) or 1.0),
                color="tab:red" if bad else "0.35",
                alpha=0.9 if bad else 0.3,
                linewidth=1.2 if bad else 0.7,
            )
    axes.set_xlabel("Iteration or time step, relative to the last one")
    axes.set_ylabel("(value − window mean) / |window mean|")
    axes.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    what = "Report-file histories over the averaging window"
    if len(shown) < total:
        what += f" ({len(shown)} of {total} cases: the largest drifts)"
    axes.set_title(what, fontsize=9)


def _surfaces(
    params: dict,
    cases: pd.DataFrame,
    mach_range,
    alpha_range,
    models: dict[str, str],
    data: str,
) -> plt.Figure:
    """Fig 8: C_L and C_M over Mach × α, with the CFD cases (called `data`) as points.

    mplot3d sorts whole artists by their mean depth, not points against the surface, so the
    points came out in front of one surface and behind the other (blended into it). Seen from
    above, as here, the surface hides nothing but points below it: the points are drawn after
    the surface, always on top, filled where the CFD value is at or above the model and open
    where it is below (the one place a reader must imagine them hidden)."""
    figure = plt.figure(figsize=(11.0, 4.6))
    mach, alpha = np.meshgrid(np.linspace(*mach_range, 41), np.linspace(*alpha_range, 41))
    handles = {}
    for index, name in enumerate(("CL", "CM")):
        axes = figure.add_subplot(1, 2, index + 1, projection="3d", computed_zorder=False)
        spec = resolve(name, models[name])
        axes.plot_surface(
            mach,
            alpha,
            evaluate(spec, params[name], alpha, mach),
            cmap="viridis",
            alpha=0.85,
            linewidth=0,
            antialiased=True,
            rstride=2,
            cstride=2,
            zorder=1,
        )
        handles.update(_case_points(axes, name, spec, params[name], cases, data))
        axes.set_xlabel(_MACH_LABEL, fontsize=8)
        axes.set_ylabel(_ALPHA_LABEL, fontsize=8)
        axes.set_zlabel(_LABELS[name].replace(" (restoring +)", ""), fontsize=8)
        axes.set_title(f"{_LABELS[name].split(' $')[0]} model ({spec.equation})", fontsize=9)
        axes.view_init(elev=22, azim=-130)
    figure.legend(
        handles.values(),
        handles.keys(),
        loc="upper center",
        bbox_to_anchor=(0.5, 0.02),
        ncols=len(handles),
        fontsize=8,
    )
    return figure


def _case_points(
    axes, name: str, spec, values: dict, cases: pd.DataFrame, data: str
) -> dict[str, Any]:
    """Fig 8's CFD points on the surface of `name`: filled at or above the model, open below,
    crossed out where not converged; the legend handles by label."""
    handles = {}
    model = evaluate(spec, values, cases["alpha_deg"], cases["mach"])
    above = cases[name] >= model
    for label, where, face in (
        (f"{data} at or above the model", above, "black"),
        (f"{data} below the model", ~above, "white"),
    ):
        handles[label] = axes.scatter(
            cases.loc[where, "mach"],
            cases.loc[where, "alpha_deg"],
            cases.loc[where, name],
            facecolor=face,
            edgecolor="black",
            linewidths=0.8,
            s=16,
            depthshade=False,
            zorder=3,
        )
    flagged = cases[~cases["converged"]]
    if len(flagged):
        handles["not converged (kept)"] = axes.scatter(
            flagged["mach"],
            flagged["alpha_deg"],
            flagged[name],
            color="tab:red",
            marker="x",
            s=40,
            depthshade=False,
            zorder=4,
        )
    return handles


def loo_drawing(loo: LooErrors | None) -> Drawing | None:
    """The figure of the leave-one-out errors of every candidate (`loo`,
    :func:`tvcaero.fit.fitting.loo_errors`), or None without a comparison."""
    if not loo:
        return None
    return Drawing("model_comparison_loo", _loo_figure, (loo,))


_CANDIDATE_MARKERS = "osD^vP*X"


def _loo_figure(errors: LooErrors) -> plt.Figure:
    """One panel per coefficient: each candidate's leave-one-out error [%] at every case
    (cases in the order of fits/cases.csv, by Mach, α)."""
    figure, panels = plt.subplots(len(errors), 1, figsize=(8.0, 2.4 * len(errors)), sharex=True)
    for axes, (name, by_model) in zip(np.atleast_1d(panels), errors.items(), strict=True):
        for index, (label, values) in enumerate(by_model.items()):
            axes.plot(
                np.arange(len(values)),
                values,
                _CANDIDATE_MARKERS[index % len(_CANDIDATE_MARKERS)],
                mfc="none",
                linestyle="none",
                label=label,
            )
        axes.axhline(0.0, color="black", linewidth=0.6)
        axes.set_ylabel(f"{name} LOO error [%]", fontsize=8)
        axes.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7, borderaxespad=0.0)
    bottom = np.atleast_1d(panels)[-1]
    bottom.set_xlabel("case (row of fits/cases.csv, from 0: by Mach, then alpha)")
    bottom.xaxis.set_major_locator(MaxNLocator(integer=True))  # cases are whole rows
    np.atleast_1d(panels)[0].set_title(
        "Leave-one-out prediction errors of every candidate model (each case predicted by the "
        "model fitted without it)",
        fontsize=9,
    )
    return figure
