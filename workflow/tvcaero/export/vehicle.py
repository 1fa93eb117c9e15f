"""The vehicle file (``examples/data/vehicle.yaml``) and its thrust curve, read as typed data.

The vehicle file holds mass properties in SI (kg, m, kg·m²; distances aft of the nose tip
``*_from_nose`` or forward of the nozzle exit ``*_from_nozzle``), the motor (thrust-curve
CSV, dry mass and inertia, BATES grains) and the launch (rail, inclination, heading); see
``examples/data/README.md``. It is read with the project's strict YAML reader
(:func:`tvcaero.settings.configfile.load_yaml`: no tags, no duplicate keys), so a missing or
non-numeric value is a :class:`~tvcaero.errors.ConfigError` naming the file, line and key.

The optional ``tvc`` block describes the thrust-vector control (gimbal limit, rate limit,
actuator time constant, gimbal point from the nose tip, controller sample rate); its values are
strings with units, converted to SI by :func:`tvcaero.settings.units.to_si` like the config's.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tvcaero.errors import ConfigError
from tvcaero.settings.configfile import load_yaml
from tvcaero.settings.units import to_si


@dataclass(frozen=True)
class Grains:
    """A stack of identical BATES grains [m, kg/m³]; the stack's centre of mass from the
    nozzle exit [m]."""

    number: int
    density: float
    outer_radius: float
    initial_inner_radius: float
    initial_height: float
    separation: float
    center_of_mass_from_nozzle: float

    @property
    def mass(self) -> float:
        """Propellant mass [kg]: number·ρ·π(r_o² − r_i²)·h."""
        annulus = math.pi * (self.outer_radius**2 - self.initial_inner_radius**2)
        return self.number * self.density * annulus * self.initial_height

    @property
    def stack_length(self) -> float:
        """Length of the stack, grains and the gaps between them [m]."""
        return self.number * self.initial_height + (self.number - 1) * self.separation


@dataclass(frozen=True)
class Tvc:
    """The thrust-vector control of the vehicle file's ``tvc`` block, in SI."""

    gimbal_limit: float  # rad, |deflection| in each of pitch and yaw
    rate_limit: float  # rad/s
    time_constant: float  # s, first-order lag of the actuator
    gimbal_from_nose: float  # m, the pivot: where the thrust acts
    sample_rate: float  # Hz, the controller's


#: The ``tvc`` keys and their physical kinds (tvcaero.settings.units).
TVC_KEYS = {
    "gimbal_limit": "angle",
    "rate_limit": "angular_velocity",
    "time_constant": "time",
    "gimbal_from_nose": "length",
    "sample_rate": "frequency",
}


@dataclass(frozen=True)
class Vehicle:
    """The vehicle's mass properties, motor and launch, in SI, positions from the nose tip."""

    name: str
    radius: float
    length: float
    airframe_mass: float
    airframe_cg: float
    airframe_inertia: tuple[float, float, float]  # I11, I22 (transverse), I33 (axial)
    motor_dry_mass: float
    motor_dry_cg: float
    motor_dry_inertia: tuple[float, float, float]
    nozzle_from_nose: float
    grains: Grains
    thrust_curve: Path
    rail_length: float
    inclination_deg: float
    heading_deg: float
    tvc: Tvc | None = None

    @property
    def propellant_cg(self) -> float:
        """The propellant's centre of mass [m from the nose tip] (fixed: BATES grains burn
        symmetrically about it)."""
        return self.nozzle_from_nose - self.grains.center_of_mass_from_nozzle

    @property
    def liftoff_mass(self) -> float:
        return self.airframe_mass + self.motor_dry_mass + self.grains.mass

    def center_of_mass(self, propellant: float) -> float:
        """The CG [m from the nose tip] with `propellant` kg left."""
        dry = self.airframe_mass + self.motor_dry_mass
        moment = self.airframe_mass * self.airframe_cg + self.motor_dry_mass * self.motor_dry_cg
        return (moment + propellant * self.propellant_cg) / (dry + propellant)


def read_vehicle(path: str | Path) -> Vehicle:
    """The vehicle of the YAML file at `path`; the thrust curve's path is relative to it."""
    data, lines = load_yaml(path)
    get = _Getter(data, lines, str(path))
    motor_dry_cg = get.number("motor.nozzle_from_nose") - get.number(
        "motor.center_of_dry_mass_from_nozzle"
    )
    grains = Grains(
        number=int(get.number("motor.grains.number")),
        **{
            key: get.number(f"motor.grains.{key}")
            for key in (
                "density",
                "outer_radius",
                "initial_inner_radius",
                "initial_height",
                "separation",
                "center_of_mass_from_nozzle",
            )
        },
    )
    return Vehicle(
        name=str(get.value("name")),
        radius=get.number("radius"),
        length=get.number("length"),
        airframe_mass=get.number("rocket_without_motor.mass"),
        airframe_cg=get.number("rocket_without_motor.center_of_mass_from_nose"),
        airframe_inertia=get.triple("rocket_without_motor.inertia"),
        motor_dry_mass=get.number("motor.dry_mass"),
        motor_dry_cg=motor_dry_cg,
        motor_dry_inertia=get.triple("motor.dry_inertia"),
        nozzle_from_nose=get.number("motor.nozzle_from_nose"),
        grains=grains,
        thrust_curve=Path(path).parent / str(get.value("motor.thrust_curve")),
        rail_length=get.number("launch.rail_length"),
        inclination_deg=get.number("launch.inclination_deg"),
        heading_deg=get.number("launch.heading_deg"),
        tvc=_tvc(get) if "tvc" in data else None,
    )


def _tvc(get: _Getter) -> Tvc:
    """The ``tvc`` block: every key present, each a positive quantity of its kind."""
    block = get.value("tvc")
    where = get.lines.get("tvc", get.name)
    if not isinstance(block, dict):
        raise ConfigError(f"{where}: tvc must be a mapping of {', '.join(TVC_KEYS)}")
    unknown = sorted(set(block) - set(TVC_KEYS))
    if unknown:
        where = get.lines.get(f"tvc.{unknown[0]}", where)
        raise ConfigError(
            f"{where}: tvc has unknown key(s) {', '.join(map(str, unknown))}; "
            f"the keys are {', '.join(TVC_KEYS)}"
        )
    values = {}
    for key, kind in TVC_KEYS.items():
        dotted = f"tvc.{key}"
        at = f"{get.lines.get(dotted, where)}: {dotted}"
        values[key] = to_si(get.value(dotted), kind, at)
        if not values[key] > 0:
            raise ConfigError(f"{at} must be positive, got {block[key]!r}")
    return Tvc(**values)


class _Getter:
    """Values of the vehicle mapping by dotted key, with the file and line in every error."""

    def __init__(self, data: dict[str, Any], lines: dict[str, str], name: str):
        self.data, self.lines, self.name = data, lines, name

    def value(self, key: str) -> Any:
        node: Any = self.data
        for part in key.split("."):
            if not isinstance(node, dict) or part not in node:
                raise ConfigError(f"{self.name}: the vehicle file has no {key}; add it (SI units)")
            node = node[part]
        return node

    def number(self, key: str, value: Any = None) -> float:
        value = self.value(key) if value is None else value
        if type(value) not in (int, float) or not math.isfinite(value):
            where = self.lines.get(key, self.name)
            raise ConfigError(f"{where}: {key} is {value!r}, expected a finite number (SI)")
        return float(value)

    def triple(self, key: str) -> tuple[float, float, float]:
        value = self.value(key)
        if not isinstance(value, list) or len(value) != 3:
            where = self.lines.get(key, self.name)
            raise ConfigError(f"{where}: {key} must be a list of 3 numbers [I11, I22, I33]")
        return tuple(self.number(f"{key}[{i}]", v) for i, v in enumerate(value))  # type: ignore[return-value]


def read_thrust_curve(path: str | Path) -> tuple[list[float], list[float]]:
    """(time [s], thrust [N]) of a thrust-curve CSV with one header line, as RocketPy's
    ``SolidMotor`` reads it: times strictly increasing from 0, thrusts finite and ≥ 0, the last
    one 0 (the burn's end)."""
    name = str(path)
    try:
        rows = list(csv.reader(Path(path).read_text(encoding="utf-8").splitlines()))
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError(f"{name}: cannot read the thrust curve ({e})") from e
    times, thrusts = [], []
    for line, row in enumerate(rows[1:], start=2):
        try:
            t, f = (float(cell) for cell in row)
        except ValueError:
            raise ConfigError(
                f"{name}, line {line}: expected two numbers: time [s], thrust [N]"
            ) from None
        if not (math.isfinite(t) and math.isfinite(f) and f >= 0):
            raise ConfigError(f"{name}, line {line}: time and thrust must be finite, thrust >= 0")
        if times and t <= times[-1]:
            raise ConfigError(
                f"{name}, line {line}: times must increase ({t:g} after {times[-1]:g})"
            )
        times.append(t)
        thrusts.append(f)
    if len(times) < 2 or times[0] != 0 or thrusts[-1] != 0:
        raise ConfigError(
            f"{name}: a thrust curve needs rows from time 0 to burnout, the last thrust 0"
        )
    return times, thrusts
