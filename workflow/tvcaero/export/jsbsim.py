"""The tvcaero model and the vehicle as a JSBSim aircraft: ``tvcaero export jsbsim``.

:func:`write_jsbsim` writes a JSBSim root directory (``FGFDMExec(root_dir=DIR)``)::

    DIR/aircraft/<name>/<name>.xml     metrics, mass balance, pad contacts, propulsion,
                                       systems (gimbal channel), aerodynamics
    DIR/aircraft/<name>/launch.xml     initial conditions on the pad (load_ic("launch"))
    DIR/engine/<motor>.xml             the solid rocket_engine (thrust table, jsbsim_thrust)
    DIR/engine/<motor>_nozzle.xml      its nozzle (exit area 0: the curve's thrust as given)

Formats: JSBSim's reference manual and the bundled examples of the ``jsbsim`` wheel
(``aircraft/J246``: gimballed engines and their actuators; ``engine/Estes_E9.xml``: a solid
``rocket_engine`` with a thrust table and its propellant tank). JSBSim 1.2–1.3 source
(``src/models/FGAerodynamics.cpp``, ``FGMassBalance.cpp``, ``propulsion/FGRocket.cpp``,
``FGTank.cpp``, ``FGThruster.cpp``, ``math/FGFunction.cpp``) for each behaviour relied on.

Frames and signs
----------------
JSBSim's structural frame (positions, inches): X aft from the nose tip, Y right, Z up; its body
frame: x forward along the axis, y right, z down; moments positive by the right-hand rule, so
pitch (M, about y) is positive nose up — the standard sign, opposite to the project's
restoring C_M (``conventions`` of the coefficients file): JSBSim's C_m is −C_M. The rocket is
axisymmetric, so the model is applied in the plane of the crossflow, as in
:mod:`tvcaero.export.rocketpy`: from JSBSim's air-relative body velocity (u, v, w),

- total angle of attack α = atan2(c, u), c = √(v² + w²) (the formulas' ``alpha``, in degrees);
  crossflow direction n = (0, v, w)/c (n = ẑ when c = 0);
- freestream at α = 0 e∞ = −x̂, lift direction at α = 0 e_L = −n; lift along
  l = sin α x̂ − cos α n, drag along the flow −(cos α x̂ + sin α n): F_x = L sin α − D cos α,
  and the normal force −(L cos α + D sin α) along n;
- restoring moment about e∞ × e_L = x̂ × n = (0, −n_z, n_y): M_y = −M·n_z (for n = ẑ, a
  positive α: JSBSim's pitching moment is −M, nose down), M_z = M·n_y;
- rate in the plane, q_α = ω·(n × x̂) = q n_z − r n_y (raises α); rate across it, q⊥ = ω·n =
  q n_y + r n_z, damped in the perpendicular plane (α = 0 there): force −L⊥·(x̂ × n), moment
  −M⊥·n; roll rate p about x̂, rolling moment (C_l)_p·q̄Sd about x̂.

Rates are JSBSim's ``velocities/[pqr]-aero-rad_sec``, airspeed ``velocities/vt-fps``, Mach
``velocities/mach``, q̄ ``aero/qbar-psf``: the loads use JSBSim's own atmosphere.

Moment centre
-------------
The AERORP is the fitted moment centre (``cg_from_nose``), and ``aero_ref_pt_shift_x`` moves
it onto the current CG every frame ((cg-x-in − X_RP)/(12·c̄) chords aft), so JSBSim adds no
r × F transfer: the moment functions are the model's moment about the current CG, C_M' = C_M +
(x_ref − x_cg)/d·(C_L cos α + C_D sin α) with the fins' arm x_AC = x_fin AC − x_cg, exactly
``AeroModel.loads(..., x_cg=cg)``.

Units (one conversion each; exact values in :mod:`tvcaero.settings.english_units`)
-----------------------------------------------------------------------------------
- lengths: m → in (÷ 0.0254) for positions, m → ft (÷ 0.3048) for S_ref [ft²], d [ft], radii;
  JSBSim's ``inertia/cg-x-in`` × 0.0254 is the CG [m from the nose tip] the damping uses;
  JSBSim's airspeed [ft/s] × 0.3048 is the V [m/s] of the damping formulas;
- masses: kg → lb (÷ 0.45359237) for weights and propellant;
- inertias: kg·m² → slug·ft² (÷ 1.3558179483314004);
- thrust: N → lbf (÷ 4.4482216152605); Isp [s] = total impulse [lbf·s] / propellant [lb];
- angles: the formulas' α is in degrees (``todegrees`` of JSBSim's radians); rates in rad/s;
- coefficients are dimensionless: forces = q̄ [psf]·S [ft²]·C [lbf], moments ×d [ft], in lbf·ft.

What is modelled: the fitted static model and damping (both planes, roll), the burn's mass,
CG and propellant inertia (a cylindrical grain burning radially), the thrust curve, a gimbal
driven by a property (through an actuator with lag, rate limit and clip when the vehicle file
has a ``tvc`` block). Not modelled: a launch rail (the rocket stands on pad contacts at its
fin tips and is free as soon as it lifts off), fin actuation, propellant slosh, flexibility.
Above the model's max_mach the JSBSim functions keep evaluating the formulas (JSBSim has no
refusal); stay below it.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement, indent, tostring

from tvcaero.export.jsbsim_aero import aerodynamics
from tvcaero.export.jsbsim_thrust import ThrustTable, thrust_table
from tvcaero.export.vehicle import Tvc, Vehicle, read_thrust_curve, read_vehicle
from tvcaero.files import write_atomic
from tvcaero.model.evaluator import AeroModel
from tvcaero.settings.english_units import KG_M2_PER_SLUG_FT2, KG_PER_LB, M_PER_FT, M_PER_IN

#: The property a controller writes to gimbal the engine [rad] (pitch: nose-up thrust
#: deflection per JSBSim's thruster pitch angle; yaw likewise); the systems pass them on.
GIMBAL_COMMANDS = ("fcs/tvcaero/gimbal-pitch-cmd-rad", "fcs/tvcaero/gimbal-yaw-cmd-rad")
#: The actuators' outputs [rad] (with a ``tvc`` block): the gimbal angle actually reached.
GIMBAL_POSITIONS = ("fcs/tvcaero/gimbal-pitch-pos-rad", "fcs/tvcaero/gimbal-yaw-pos-rad")
#: Fixed thrust-line offsets [rad] added after the actuators (with a ``tvc`` block).
MISALIGNMENTS = ("fcs/tvcaero/misalignment-pitch-rad", "fcs/tvcaero/misalignment-yaw-rad")
INSTALL_HINT = "pip install -e '.[jsbsim]'"


def jsbsim_name(text: str) -> str:
    """A file and directory name for JSBSim from a vehicle or motor name: lower case letters,
    digits and underscores (``tvcaero example vehicle`` → ``tvcaero_example_vehicle``)."""
    name = re.sub(r"[^a-z0-9]+", "_", text.lower()).strip("_")
    return name or "vehicle"


def write_jsbsim(coefficients: str | Path, vehicle: str | Path, output: str | Path) -> str:
    """Write the JSBSim root for the coefficients file and the vehicle file into `output`;
    returns the aircraft's name (``FGFDMExec.load_model(name)``)."""
    model = AeroModel.from_json(coefficients)
    return write_root(model, read_vehicle(vehicle), output, str(coefficients))


def write_root(
    model: AeroModel,
    spec: Vehicle,
    output: str | Path,
    source: str,
    with_aero: bool = True,
    controller: Element | None = None,
    systems: tuple[Element, ...] = (),
    motor_scale: tuple[float, float] = (1.0, 1.0),
) -> str:
    """Write the JSBSim root of `model` and `spec` into `output` (`with_aero` False: an empty
    ``<aerodynamics>``, the vehicle in vacuum, for tvcaero.control's no-aero flight;
    `controller`: a ``<system>`` run before the gimbal channel, tvcaero.control.fcs's;
    `systems`: more ``<system>`` elements, after it; `motor_scale`: the thrust curve's total
    impulse and burn time scaled by these factors, the thrust by their ratio, the
    propellant mass kept)."""
    times, thrusts = read_thrust_curve(spec.thrust_curve)
    impulse, burn = motor_scale
    if motor_scale != (1.0, 1.0):
        times = [t * burn for t in times]
        thrusts = [f * impulse / burn for f in thrusts]
    table = thrust_table(times, thrusts, spec.grains.mass, str(spec.thrust_curve))
    name = jsbsim_name(spec.name)
    motor = jsbsim_name(spec.thrust_curve.stem)
    root = Path(output)
    files = {
        root / "aircraft" / name / f"{name}.xml": aircraft(
            model, spec, name, motor, source, with_aero, controller, systems
        ),
        root / "aircraft" / name / "launch.xml": launch_conditions(spec, model),
        root / "engine" / f"{motor}.xml": engine(table, spec.thrust_curve.name),
        root / "engine" / f"{motor}_nozzle.xml": nozzle(),
    }
    for path, element in files.items():
        write_atomic(path, xml_text(element))
    return name


#: The declaration ElementTree.write(encoding="utf-8", xml_declaration=True) writes.
XML_DECLARATION = "<?xml version='1.0' encoding='utf-8'?>\n"


def xml_text(element: Element) -> str:
    """`element` indented, after the XML declaration ElementTree writes for UTF-8 (serialised
    to a str at once: a third faster than through an encoding writer, the same text)."""
    indent(element, space="  ")
    return XML_DECLARATION + tostring(element, encoding="unicode") + "\n"


def _triplet(parent: Element, tag: str, xyz, unit: str, **attributes) -> Element:
    element = SubElement(parent, tag, unit=unit, **attributes)
    for axis, value in zip("xyz", xyz, strict=True):
        SubElement(element, axis).text = repr(float(value))
    return element


def _quantity(parent: Element, tag: str, value: float, unit: str | None = None) -> Element:
    element = SubElement(parent, tag, **({"unit": unit} if unit else {}))
    element.text = repr(float(value))
    return element


def aircraft(
    model: AeroModel,
    spec: Vehicle,
    name: str,
    motor: str,
    source: str,
    with_aero: bool = True,
    controller: Element | None = None,
    systems: tuple[Element, ...] = (),
) -> Element:
    """The ``<fdm_config>`` of the vehicle (`controller`: a ``<system>`` before the gimbal's;
    `systems` after it)."""
    fdm = Element("fdm_config", name=name, version="2.0", release="BETA")
    header = SubElement(fdm, "fileheader")
    SubElement(header, "author").text = "tvcaero export jsbsim"
    SubElement(header, "description").text = (
        f"{spec.name}: aerodynamics from {Path(source).name} (tvcaero), evaluated as "
        "functions of the fitted formulas; see tvcaero.export.jsbsim for frames and units"
    )
    fdm.append(metrics(model))
    fdm.append(mass_balance(spec))
    fdm.append(ground_reactions(model, spec))
    fdm.append(propulsion(spec, motor))
    if controller is not None:
        fdm.append(controller)
    fdm.append(gimbal_system(spec.tvc, declare=controller is None))
    for system in systems:
        fdm.append(system)
    fdm.append(aerodynamics(model, source) if with_aero else Element("aerodynamics"))
    return fdm


def metrics(model: AeroModel) -> Element:
    """S_ref as the wing area, d as span and chord, the AERORP at the fitted moment centre."""
    element = Element("metrics")
    _quantity(element, "wingarea", model.reference_area / M_PER_FT**2, "FT2")
    _quantity(element, "wingspan", model.reference_length / M_PER_FT, "FT")
    _quantity(element, "chord", model.reference_length / M_PER_FT, "FT")
    for point, x in (("AERORP", model.cg_from_nose / M_PER_IN), ("EYEPOINT", 0.0), ("VRP", 0.0)):
        _triplet(element, "location", (x, 0.0, 0.0), "IN", name=point)
    return element


def _inertia(parent: Element, inertia: tuple[float, float, float]) -> None:
    """I33 (axial) as ixx, I11 and I22 as iyy and izz [slug·ft²]."""
    axial, transverse = inertia[2], inertia[:2]
    for tag, value in zip(("ixx", "iyy", "izz"), (axial, *transverse), strict=True):
        _quantity(parent, tag, value / KG_M2_PER_SLUG_FT2, "SLUG*FT2")


def mass_balance(spec: Vehicle) -> Element:
    """The airframe as the empty weight, the motor case as a point mass (propellant: tank)."""
    element = Element("mass_balance")
    _inertia(element, spec.airframe_inertia)
    _quantity(element, "emptywt", spec.airframe_mass / KG_PER_LB, "LBS")
    _triplet(element, "location", (spec.airframe_cg / M_PER_IN, 0.0, 0.0), "IN", name="CG")
    case = SubElement(element, "pointmass", name="motor case, closures and nozzle")
    _inertia(case, spec.motor_dry_inertia)
    _quantity(case, "weight", spec.motor_dry_mass / KG_PER_LB, "LBS")
    _triplet(case, "location", (spec.motor_dry_cg / M_PER_IN, 0.0, 0.0), "IN")
    return element


def _contact_points(model: AeroModel, spec: Vehicle) -> list[tuple[float, float, float]]:
    """The fin tips' trailing edges [m, structural axes]: four pad contacts (X, Y, Z)."""
    geometry = model.document["dynamic"]["geometry"]
    tip = geometry["body_radius_at_fins"]["value"] + geometry["span"]["value"]
    aft = geometry["fin_trailing_edge_from_nose"]["value"]
    return [(aft, y, z) for y, z in ((tip, 0.0), (0.0, tip), (-tip, 0.0), (0.0, -tip))]


def ground_reactions(model: AeroModel, spec: Vehicle) -> Element:
    """Four STRUCTURE contacts at the fin tips: the launch pad. Springs compress 0.1 in under
    the lift-off weight shared by two contacts, critically damped."""
    element = Element("ground_reactions")
    weight_lbs = spec.liftoff_mass / KG_PER_LB
    spring = weight_lbs / 2.0 / (0.1 / 12.0)  # lbf/ft
    mass_slug = spec.liftoff_mass / (KG_PER_LB * 32.174049)
    damping = 2.0 * math.sqrt(spring * mass_slug / 2.0)
    for index, (x, y, z) in enumerate(_contact_points(model, spec)):
        contact = SubElement(element, "contact", type="STRUCTURE", name=f"fin tip {index + 1}")
        _triplet(contact, "location", (x / M_PER_IN, y / M_PER_IN, z / M_PER_IN), "IN")
        _quantity(contact, "static_friction", 0.8)
        _quantity(contact, "dynamic_friction", 0.5)
        _quantity(contact, "spring_coeff", spring, "LBS/FT")
        _quantity(contact, "damping_coeff", damping, "LBS/FT/SEC")
    return element


def propulsion(spec: Vehicle, motor: str) -> Element:
    """The motor, thrust along the body axis at the nozzle exit (at the gimbal pivot when the
    vehicle has a ``tvc`` block: JSBSim rotates the thrust about the thruster's location),
    fed by the propellant tank."""
    element = Element("propulsion")
    engine_element = SubElement(element, "engine", file=motor)
    SubElement(engine_element, "feed").text = "0"
    thruster = SubElement(engine_element, "thruster", file=f"{motor}_nozzle")
    x = spec.nozzle_from_nose if spec.tvc is None else spec.tvc.gimbal_from_nose
    _triplet(thruster, "location", (x / M_PER_IN, 0.0, 0.0), "IN")
    _triplet(thruster, "orient", (0.0, 0.0, 0.0), "DEG")
    grains = spec.grains
    tank = SubElement(element, "tank", type="FUEL")
    _triplet(tank, "location", (spec.propellant_cg / M_PER_IN, 0.0, 0.0), "IN")
    _quantity(tank, "radius", grains.outer_radius / M_PER_FT, "FT")
    grain = SubElement(tank, "grain_config", type="CYLINDRICAL")
    _quantity(grain, "length", grains.stack_length / M_PER_FT, "FT")
    _quantity(grain, "bore_diameter", 2.0 * grains.initial_inner_radius / M_PER_FT, "FT")
    _quantity(tank, "capacity", grains.mass / KG_PER_LB, "LBS")
    _quantity(tank, "contents", grains.mass / KG_PER_LB, "LBS")
    return element


def gimbal_system(tvc: Tvc | None = None, declare: bool = True) -> Element:
    """The gimbal channel: each command property drives the engine's pitch or yaw angle.

    Without a ``tvc`` block a pass-through (gain 1). With one, the command clipped to ± the
    gimbal limit (a ``<pure_gain>``), then JSBSim's ``<actuator>`` as in the J246 example's
    effectors: a first-order lag ``<lag>`` = 1/τ (JSBSim's lag filter C1/(s + C1),
    ``FGActuator``), the rate limit [rad/s] and the clip to ± the gimbal limit;
    then a ``<summer>`` adds the thrust misalignment (:data:`MISALIGNMENTS`, a fixed offset
    of the thrust line, 0 unless set) before the engine's angle."""
    system = Element("system", name="tvcaero gimbal")
    for command in GIMBAL_COMMANDS if declare else ():  # else a controller's outputs
        SubElement(system, "property", value="0.0").text = command
    if tvc is not None:
        for offset in MISALIGNMENTS:
            SubElement(system, "property", value="0.0").text = offset
    channel = SubElement(system, "channel", name="gimbal")
    for index, (command, axis) in enumerate(zip(GIMBAL_COMMANDS, ("pitch", "yaw"), strict=True)):
        engine_angle = f"propulsion/engine[0]/{axis}-angle-rad"
        if tvc is None:
            gain = SubElement(channel, "pure_gain", name=f"fcs/tvcaero/gimbal-{axis}-rad")
            SubElement(gain, "input").text = command
            SubElement(gain, "gain").text = "1.0"
            SubElement(gain, "output").text = engine_angle
            continue
        # the command clipped first: the actuator's lag state would otherwise wind up past
        # the stop (its own clip acts on its output only) and leave it late
        limited = SubElement(
            channel, "pure_gain", name=f"fcs/tvcaero/gimbal-{axis}-cmd-limited-rad"
        )
        SubElement(limited, "input").text = command
        SubElement(limited, "gain").text = "1.0"
        clip = SubElement(limited, "clipto")
        _quantity(clip, "min", -tvc.gimbal_limit)
        _quantity(clip, "max", tvc.gimbal_limit)
        actuator = SubElement(channel, "actuator", name=GIMBAL_POSITIONS[index])
        SubElement(actuator, "input").text = limited.get("name")
        _quantity(actuator, "lag", 1.0 / tvc.time_constant)
        _quantity(actuator, "rate_limit", tvc.rate_limit)
        clip = SubElement(actuator, "clipto")
        _quantity(clip, "min", -tvc.gimbal_limit)
        _quantity(clip, "max", tvc.gimbal_limit)
        summer = SubElement(channel, "summer", name=f"fcs/tvcaero/thrust-{axis}-angle-rad")
        SubElement(summer, "input").text = GIMBAL_POSITIONS[index]
        SubElement(summer, "input").text = MISALIGNMENTS[index]
        SubElement(summer, "output").text = engine_angle
    return system


def engine(table: ThrustTable, curve: str) -> Element:
    """The solid ``rocket_engine`` of the thrust table (see :mod:`.jsbsim_thrust`)."""
    element = Element("rocket_engine", name=f"tvcaero motor from {curve}")
    _quantity(element, "isp", table.isp)
    _quantity(element, "builduptime", table.buildup_time)
    thrust = SubElement(
        element, "thrust_table", name="propulsion/thrust_prop_remain", type="internal"
    )
    data = SubElement(thrust, "tableData")
    data.text = "\n" + "".join(f"{w!r} {f!r}\n" for w, f in table.rows)
    return element


def nozzle() -> Element:
    """A nozzle of exit area 0: JSBSim subtracts p·A_exit from the vacuum thrust, and the
    curve's thrust is already the delivered one."""
    element = Element("nozzle", name="tvcaero nozzle")
    _quantity(element, "area", 0.0, "FT2")
    return element


def launch_conditions(spec: Vehicle, model: AeroModel) -> Element:
    """``<initialize>``: at rest on the pad at sea level, pitched to the launch inclination on
    the launch heading, the lowest contact on the ground."""
    theta = math.radians(spec.inclination_deg)
    cg = spec.center_of_mass(spec.grains.mass)
    # height of the CG above each contact: body x up by sin θ, body z down by cos θ
    heights = [
        (x - cg) * math.sin(theta) - z * math.cos(theta) for x, _, z in _contact_points(model, spec)
    ]
    element = Element("initialize", name="launch")
    for tag, value, unit in (
        ("ubody", 0.0, "FT/SEC"),
        ("vbody", 0.0, "FT/SEC"),
        ("wbody", 0.0, "FT/SEC"),
        ("latitude", 0.0, "DEG"),
        ("longitude", 0.0, "DEG"),
        ("phi", 0.0, "DEG"),
        ("theta", spec.inclination_deg, "DEG"),
        ("psi", spec.heading_deg, "DEG"),
        ("elevation", 0.0, "FT"),
        ("altitudeAGL", max(heights) / M_PER_FT, "FT"),
    ):
        _quantity(element, tag, value, unit)
    return element


__all__ = [
    "GIMBAL_COMMANDS",
    "GIMBAL_POSITIONS",
    "MISALIGNMENTS",
    "jsbsim_name",
    "write_jsbsim",
    "write_root",
]
