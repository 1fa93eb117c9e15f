"""The ``<aerodynamics>`` element of the JSBSim export: the tvcaero model as JSBSim functions.

Every quantity is a JSBSim ``<function>`` evaluated each frame, no table: the static
coefficients are the coefficients file's formula texts translated by
:mod:`~tvcaero.export.formula_xml`, the damping terms the formulas of
:class:`tvcaero.aero.damping.FinSetDamping` with its constants, the moment transfer that of
:meth:`tvcaero.model.evaluator.AeroModel.coefficients`. Frames, signs and units: see
:mod:`tvcaero.export.jsbsim`. The named intermediate results are properties under
``aero/tvcaero/`` (``alpha-deg``, ``CL``, ``CM-cg``, …), for output and for a later controller.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from xml.etree.ElementTree import Element, SubElement

from tvcaero.aero import damping
from tvcaero.export.formula_xml import formula_element, property_element, value_element
from tvcaero.fit.document import fin_set
from tvcaero.fit.uncertainty import Prediction
from tvcaero.model.evaluator import AeroModel
from tvcaero.settings.english_units import M_PER_FT, M_PER_IN

P = "aero/tvcaero/"
#: Appends one element to a parent and returns it.
Build = Callable[[Element], Element]
#: Below this airspeed [ft/s] the functions use it instead (no division by zero at rest;
#: q̄ = ½ρV² makes every load vanish there anyway).
MIN_SPEED_FPS = 1e-6


def _p(name: str) -> Build:
    """A ``<property>``."""
    return partial(property_element, name=name)


def _v(number: float) -> Build:
    """A ``<value>``."""
    return partial(value_element, number=number)


def _n(op: str, *children: Build) -> Build:
    """An ``<op>`` element holding `children`."""

    def build(parent: Element) -> Element:
        element = SubElement(parent, op)
        for child in children:
            child(element)
        return element

    return build


def _define(aero: Element, name: str, body: Build) -> Build:
    """Append ``<function name="aero/tvcaero/name">body</function>``; returns its property."""
    body(SubElement(aero, "function", name=P + name))
    return _p(P + name)


def aerodynamics(model: AeroModel, source: str) -> Element:
    """The ``<aerodynamics>`` element of `model` (read from `source`, named in messages)."""
    aero = Element("aerodynamics")
    _flow_functions(aero)
    _static_functions(aero, model, source)
    _damping_functions(aero, model)
    _load_axes(aero)
    _follow_the_cg(aero, model)
    return aero


def _follow_the_cg(aero: Element, model: AeroModel) -> None:
    """``aero_ref_pt_shift_x``: the AERORP (the fitted moment centre) moved onto the current CG
    each frame, (cg-x-in − X_RP)/(12·c̄) chords aft, so JSBSim transfers no moment."""
    rp_in = model.cg_from_nose / M_PER_IN
    chord_in = model.reference_length / M_PER_IN
    shift = SubElement(SubElement(aero, "aero_ref_pt_shift_x"), "function")
    _n("quotient", _n("difference", _p("inertia/cg-x-in"), _v(rp_in)), _v(chord_in))(shift)


def _flow_functions(aero: Element) -> None:
    """Total angle of attack, crossflow direction and the rates in and across its plane."""
    u, v, w = (_p(f"velocities/{c}-aero-fps") for c in "uvw")
    speed = _define(aero, "speed-fps", _n("max", _p("velocities/vt-fps"), _v(MIN_SPEED_FPS)))
    cross = _define(
        aero, "cross-fps", _n("sqrt", _n("sum", _n("pow", v, _v(2)), _n("pow", w, _v(2))))
    )
    _define(aero, "alpha-deg", _n("todegrees", _n("atan2", cross, u)))
    has_cross = _n("gt", cross, _v(0.0))
    ny = _define(aero, "ny", _n("ifthen", has_cross, _n("quotient", v, cross), _v(0.0)))
    nz = _define(aero, "nz", _n("ifthen", has_cross, _n("quotient", w, cross), _v(1.0)))
    q, r = _p("velocities/q-aero-rad_sec"), _p("velocities/r-aero-rad_sec")
    _define(aero, "q-plane-rad_sec", _n("difference", _n("product", q, nz), _n("product", r, ny)))
    _define(aero, "q-across-rad_sec", _n("sum", _n("product", q, ny), _n("product", r, nz)))
    _define(aero, "cos-alpha", _n("quotient", u, speed))
    _define(aero, "sin-alpha", _n("quotient", cross, speed))
    _define(aero, "speed-mps", _n("product", speed, _v(M_PER_FT)))
    _define(aero, "x-cg-m", _n("product", _p("inertia/cg-x-in"), _v(M_PER_IN)))


def _static_functions(aero: Element, model: AeroModel, source: str) -> None:
    """C_L, C_D, C_M from the file's formulas with the parameters `model` evaluates (the fit's,
    or for a model of ``AeroModel.sample`` its ensemble row); C_M moved to the current CG as
    AeroModel does."""
    coefficients, parameters = model.document["coefficients"], model.parameters
    scatter = model.scatter
    for name in ("CL", "CD", "CM"):
        entry = coefficients[name]
        bindings = {
            "alpha": _p(P + "alpha-deg"),
            "mach": _p("velocities/mach"),
            **{key: _v(value) for key, value in parameters[name].items()},
        }
        function = SubElement(aero, "function", name=P + name)
        description = f"{name} = {entry['formula']}"
        where = f"coefficients.{name}.formula of {source}"
        if name in scatter:  # a prediction draw: C·(1 + e + z·σ_mf(α, M)) (AeroModel.sample)
            e, z = scatter[name]
            prediction = Prediction.from_block(entry["prediction"], model.document["validity"])
            SubElement(
                function, "description"
            ).text = f"{description}, times 1 + e + z*sigma_mf(alpha, mach), e = {e!r}, z = {z!r}"
            product = SubElement(function, "product")
            formula_element(product, entry["formula"], bindings, where)
            _scatter_factor(prediction, e, z)(product)
        else:
            SubElement(function, "description").text = description
            formula_element(function, entry["formula"], bindings, where)
    # C_M' = C_M + (x_ref − x_cg)/d·(C_L cos α + C_D sin α)  (AeroModel.coefficients)
    arm = _n(
        "quotient",
        _n("difference", _v(model.cg_from_nose), _p(P + "x-cg-m")),
        _v(model.reference_length),
    )
    normal = _n(
        "sum",
        _n("product", _p(P + "CL"), _p(P + "cos-alpha")),
        _n("product", _p(P + "CD"), _p(P + "sin-alpha")),
    )
    _define(aero, "CM-cg", _n("sum", _p(P + "CM"), _n("product", arm, normal)))


def _scatter_factor(prediction: Prediction, e: float, z: float) -> Build:
    """1 + e + z·σ_mf(α, M) of a prediction draw, σ_mf = model_form_percent/100·(1 + g), g =
    max(0, |α| − α_max)/α_max + max(0, M − M_max, M_min − M)/(M_max − M_min)
    (:meth:`tvcaero.fit.uncertainty.Prediction.model_form`, the same guards on the widths); the
    constant 1 + e when the file has no model-form term."""
    if prediction.model_form_percent == 0 or z == 0:
        return _v(1.0 + e)
    alpha_max = max(prediction.alpha_max, 1e-12)
    width = max(prediction.mach_max - prediction.mach_min, 1e-12)
    mach = _p("velocities/mach")
    grow = _n(
        "sum",
        _n("quotient", _n("max", _n("difference", _n("abs", _p(P + "alpha-deg")),
                                    _v(prediction.alpha_max)), _v(0.0)), _v(alpha_max)),
        _n("quotient", _n("max", _n("difference", mach, _v(prediction.mach_max)),
                          _n("difference", _v(prediction.mach_min), mach), _v(0.0)), _v(width)),
    )  # fmt: skip
    sigma = _n("product", _v(prediction.model_form_percent / 100.0), _n("sum", _v(1.0), grow))
    return _n("sum", _v(1.0 + e), _n("product", _v(z), sigma))


def _damping_functions(aero: Element, model: AeroModel) -> None:
    """(C_L)_q, (C_M)_q in and across the plane of α, and (C_l)_p (corrected Eqs 10–14), with
    the constants of the FinSetDamping that AeroModel builds from the same document."""
    document = model.document
    options = document["dynamic"]["options"]
    fins = damping.FinSetDamping.build(
        fin_set(document),
        model.reference_area,
        model.reference_length,
        fin_count_factor=options["fin_count_factor"],
        body_interference=options["body_interference"],
    )
    one_minus_m2 = _n("difference", _v(1.0), _n("pow", _p("velocities/mach"), _v(2)))
    # C_Nα,fins = numerator / (1 + √(1 + (1 − M²)·K²))
    shape = _n("product", one_minus_m2, _v(fins.slope_shape_squared))
    slope = _define(
        aero,
        "CN-alpha-fins",
        _n(
            "quotient",
            _v(fins.slope_numerator),
            _n("sum", _v(1.0), _n("sqrt", _n("sum", _v(1.0), shape))),
        ),
    )
    arm = _define(aero, "x-ac-m", _n("difference", _v(fins.aerodynamic_center), _p(P + "x-cg-m")))
    for plane in ("plane", "across"):
        rate = _p(f"{P}q-{plane}-rad_sec")
        angle = _n("atan", _n("quotient", _n("product", rate, arm), _p(P + "speed-mps")))
        lift = _define(aero, f"CL-q-{plane}", _n("product", slope, angle))
        _define(
            aero,
            f"CM-q-{plane}",
            _n("product", _n("quotient", arm, _v(model.reference_length)), lift),
        )
    # (C_l)_p = −K·p/(V·√(1 − M²))
    _define(
        aero,
        "Cl-p",
        _n(
            "quotient",
            _n("product", _v(-fins.roll_constant), _p("velocities/p-aero-rad_sec")),
            _n("product", _p(P + "speed-mps"), _n("sqrt", one_minus_m2)),
        ),
    )


def _load_axes(aero: Element) -> None:
    """Body-axis forces [lbf] and moments about the CG [lbf·ft] (module docstring of
    :mod:`tvcaero.export.jsbsim`)."""
    # q̄·S from aero/qbar-psf (FGAuxiliary, this frame), not aero/qbar-area: FGAerodynamics
    # updates that only after it has evaluated these (pre-)functions, so it lags a frame
    qs = _n("product", _p("aero/qbar-psf"), _p("metrics/Sw-sqft"))
    qsd = _n("product", qs, _p("metrics/cbarw-ft"))
    ny, nz, cos, sin = (_p(P + k) for k in ("ny", "nz", "cos-alpha", "sin-alpha"))
    lift = _define(
        aero, "lift-lbs", _n("product", qs, _n("sum", _p(P + "CL"), _p(P + "CL-q-plane")))
    )
    drag = _define(aero, "drag-lbs", _n("product", qs, _p(P + "CD")))
    across = _define(aero, "lift-across-lbs", _n("product", qs, _p(P + "CL-q-across")))
    normal = _define(
        aero,
        "normal-lbs",
        _n("product", _v(-1.0), _n("sum", _n("product", lift, cos), _n("product", drag, sin))),
    )
    pitch = _define(
        aero,
        "pitch-restoring-lbsft",
        _n("product", qsd, _n("sum", _p(P + "CM-cg"), _p(P + "CM-q-plane"))),
    )
    across_moment = _define(aero, "pitch-across-lbsft", _n("product", qsd, _p(P + "CM-q-across")))
    axes = {
        "X": _n("difference", _n("product", lift, sin), _n("product", drag, cos)),
        "Y": _n("sum", _n("product", normal, ny), _n("product", across, nz)),
        "Z": _n("difference", _n("product", normal, nz), _n("product", across, ny)),
        "ROLL": _n("product", qsd, _p(P + "Cl-p")),
        "PITCH": _n(
            "difference", _n("product", _v(-1.0), pitch, nz), _n("product", across_moment, ny)
        ),
        "YAW": _n("difference", _n("product", pitch, ny), _n("product", across_moment, nz)),
    }
    for axis, body in axes.items():
        element = SubElement(aero, "axis", name=axis, frame="BODY")
        body(SubElement(element, "function", name=f"{P}{axis.lower()}"))
