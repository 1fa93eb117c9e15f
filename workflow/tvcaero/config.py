"""The pipeline's settings: ``config.yaml`` checked against its schema, then converted to SI.

The schema (``workflow/schemas/config.schema.yaml``) rejects unknown keys and wrong types;
this module reads every dimensional value with pint (:mod:`tvcaero.units`) and checks what a
schema cannot: that the frame vectors are orthogonal unit vectors. Everything downstream gets
plain SI floats, so the Snakemake rules can pass them through ``params:``.
"""

from __future__ import annotations

import copy
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .errors import ConfigError
from .files import SCHEMA_DIR
from .units import to_si

CONFIG_SCHEMA = SCHEMA_DIR / "config.schema.yaml"
_UNIT_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Frame:
    """Unit vectors of the export's coordinates: the flow direction and the lift direction at
    α = 0. Positive α tilts the flow toward `lift`."""

    freestream: tuple[float, float, float]
    lift: tuple[float, float, float]

    @property
    def pitch_axis(self) -> np.ndarray:
        """freestream × lift: the axis about which a positive moment restores toward α = 0."""
        return np.cross(self.freestream, self.lift)


@dataclass(frozen=True)
class Freestream:
    """Default freestream state of every case [Pa, K, -, J/(kg·K)]."""

    pressure: float
    temperature: float
    gamma: float
    gas_constant: float


@dataclass(frozen=True)
class Reference:
    """Reference area S_ref [m²], length d [m] and moment centre [m, export coordinates]."""

    area: float
    length: float
    moment_center: tuple[float, float, float]


@dataclass(frozen=True)
class Settings:
    """Everything the pipeline reads from ``config.yaml``, in SI units."""

    manifest: str
    half_domain: bool
    frame: Frame
    freestream: Freestream
    reference: Reference
    reference_text: dict[str, Any]
    geometry: dict[str, Any]
    geometry_text: dict[str, Any]
    damping: dict[str, bool]
    report_definitions: dict[str, dict[str, Any]]
    fluent_reference: dict[str, float] | None
    convergence: dict[str, Any]
    tables: dict[str, dict[str, float]]
    max_mach: float

    def reduction_params(self) -> dict[str, Any]:
        """The values the per-case reduction needs, as plain data for Snakemake ``params:``."""
        return {
            "half_domain": self.half_domain,
            "frame": asdict(self.frame),
            "reference": asdict(self.reference),
        }

    def report_params(self) -> dict[str, Any]:
        """What reading report-file histories needs, as plain data for ``params:``."""
        return {
            "definitions": self.report_definitions,
            "fluent_reference": self.fluent_reference,
            "convergence": self.convergence,
        }


def validate_config(config: dict[str, Any]) -> None:
    """Check `config` against the schema (filling its defaults), raising :class:`ConfigError`
    that lists every problem with its key path."""
    import jsonschema
    import yaml

    schema = yaml.safe_load(CONFIG_SCHEMA.read_text())
    validator = _filling_defaults(jsonschema.Draft202012Validator)(schema)
    problems = sorted(validator.iter_errors(config), key=lambda e: list(map(str, e.path)))
    if problems:
        lines = [
            f"  - {'.'.join(map(str, e.path)) or '(top level)'}: {e.message}" for e in problems
        ]
        raise ConfigError(
            "config.yaml does not match workflow/schemas/config.schema.yaml:\n" + "\n".join(lines)
        )


def _filling_defaults(validator_class):
    """A validator that also writes each property's schema ``default`` into the instance, as
    Snakemake's own ``validate`` does (the recipe of the jsonschema FAQ)."""
    import jsonschema

    check_properties = validator_class.VALIDATORS["properties"]

    def properties(validator, properties, instance, schema):
        if validator.is_type(instance, "object"):
            for name, subschema in properties.items():
                if "default" in subschema:
                    instance.setdefault(name, copy.deepcopy(subschema["default"]))
        yield from check_properties(validator, properties, instance, schema)

    return jsonschema.validators.extend(validator_class, {"properties": properties})


def load_settings(config: dict[str, Any]) -> Settings:
    """Validate `config` (the parsed ``config.yaml``) and convert it to :class:`Settings`."""
    validate_config(config)
    exports, freestream, reference = config["exports"], config["freestream"], config["reference"]
    frame = _frame(exports["frame"])
    center = reference["moment_center"]
    return Settings(
        manifest=exports["manifest"],
        half_domain=exports["half_domain"],
        frame=frame,
        freestream=Freestream(
            pressure=_positive(freestream["pressure"], "pressure", "freestream.pressure"),
            temperature=_positive(
                freestream["temperature"], "temperature", "freestream.temperature"
            ),
            gamma=float(freestream["gamma"]),
            gas_constant=_positive(
                freestream["gas_constant"], "specific_gas_constant", "freestream.gas_constant"
            ),
        ),
        reference=Reference(
            area=_positive(reference["area"], "area", "reference.area"),
            length=_positive(reference["length"], "length", "reference.length"),
            moment_center=tuple(  # type: ignore[arg-type]
                to_si(c, "length", f"reference.moment_center[{i}]") for i, c in enumerate(center)
            ),
        ),
        reference_text={
            "area": reference["area"],
            "length": reference["length"],
            "moment_center": list(center),
        },
        geometry=_geometry(config["geometry"], config["damping"]),
        geometry_text=dict(config["geometry"]),
        damping=dict(config["damping"]),
        report_definitions=_report_definitions(config["report_definitions"]),
        fluent_reference=_fluent_reference(config),
        convergence=dict(config["convergence"]),
        tables=_tables(config["tables"], config["model"]["max_mach"]),
        max_mach=float(config["model"]["max_mach"]),
    )


def _tables(tables: dict[str, dict[str, float]], max_mach: float) -> dict[str, dict[str, float]]:
    """The lookup-table grid, checked: whole numbers of steps, Mach in [0, model.max_mach]."""
    for name, axis in tables.items():
        try:
            grid_axis(axis["min"], axis["max"], axis["step"], name)
        except ValueError as e:
            raise ConfigError(str(e)) from e
    if tables["mach"]["max"] > max_mach or tables["mach"]["min"] < 0:
        raise ConfigError(
            f"tables.mach: the grid ({tables['mach']['min']:g} to {tables['mach']['max']:g}) "
            f"must lie in [0, model.max_mach = {max_mach:g}]: lower tables.mach.max, or raise "
            "model.max_mach (below 1: the model is subsonic)"
        )
    return {name: dict(axis) for name, axis in tables.items()}


def _report_definitions(definitions: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Each definition with its vectors as unit vectors and its centre in m."""
    converted = {}
    for name, definition in sorted(definitions.items()):
        where = f"report_definitions.{name}"
        kind = definition["kind"]
        is_force = kind.startswith("force")
        wanted, unwanted = (
            (("direction",), ("axis", "center"))
            if is_force
            else (("axis", "center"), ("direction",))
        )
        missing = [k for k in wanted if k not in definition]
        extra = [k for k in unwanted if k in definition]
        if missing or extra:
            raise ConfigError(
                f"{where}: a {kind} definition needs {' and '.join(wanted)}"
                + (f" and takes no {', '.join(extra)}" if extra else "")
            )
        entry: dict[str, Any] = {
            "kind": "force" if is_force else "moment",
            "coefficient": kind.endswith("_coefficient"),
        }
        if is_force:
            direction = definition["direction"]
            entry["direction"] = (
                direction if isinstance(direction, str) else _unit(direction, f"{where}.direction")
            )
        else:
            entry["axis"] = _unit(definition["axis"], f"{where}.axis")
            entry["center"] = [
                to_si(c, "length", f"{where}.center[{i}]")
                for i, c in enumerate(definition["center"])
            ]
        converted[name] = entry
    return converted


def _fluent_reference(config: dict[str, Any]) -> dict[str, float] | None:
    values = config.get("fluent_reference_values")
    coefficients = [
        n for n, d in config["report_definitions"].items() if d["kind"].endswith("_coefficient")
    ]
    if values is None:
        if coefficients:
            raise ConfigError(
                f"report_definitions {coefficients} are coefficients: give "
                "fluent_reference_values (area, length, density, velocity), the values Fluent "
                "normalised them with"
            )
        return None
    kinds = {"area": "area", "length": "length", "density": "density", "velocity": "velocity"}
    return {
        k: _positive(values[k], kind, f"fluent_reference_values.{k}") for k, kind in kinds.items()
    }


def _unit(vector: list[float], where: str) -> list[float]:
    """`vector` as a list of floats, checked to be a unit vector."""
    array = np.asarray(vector, dtype=float)
    length = float(np.linalg.norm(array))
    if abs(length - 1) > _UNIT_TOLERANCE:
        raise ConfigError(
            f"{where}: {list(vector)} is not a unit vector (its length is {length:.6g}); "
            "give a unit vector"
        )
    return array.tolist()


#: Geometry lengths and whether each may be zero.
_GEOMETRY_LENGTHS = {
    "root_chord": False,
    "tip_chord": True,
    "span": False,
    "leading_edge_sweep_length": True,
    "body_radius_at_fins": False,
    "fin_trailing_edge_from_nose": False,
    "cg_from_nose": False,
}


def _geometry(geometry: dict[str, Any], damping: dict[str, bool]) -> dict[str, Any]:
    """The geometry section in SI [m], checked for lengths a fin set can have."""
    values: dict[str, Any] = {"fin_count": geometry["fin_count"]}
    for key, may_be_zero in _GEOMETRY_LENGTHS.items():
        where = f"geometry.{key}"
        values[key] = to_si(geometry[key], "length", where)
        if values[key] < 0 or (values[key] == 0 and not may_be_zero):
            raise ConfigError(f"{where}: {geometry[key]!r} must be positive")
    if values["fin_trailing_edge_from_nose"] < values["root_chord"]:
        raise ConfigError(
            "geometry.fin_trailing_edge_from_nose must be at least the root chord: the fin's "
            "root leading edge would be ahead of the nose tip"
        )
    if damping["fin_count_factor"] and values["fin_count"] < 3:
        raise ConfigError(
            f"geometry.fin_count = {values['fin_count']}: the N/2 rule of damping.fin_count_factor "
            "holds for 3 or more equally spaced fins; set damping.fin_count_factor: false and "
            "check the slope for your layout"
        )
    return values


def _positive(text: object, kind: str, where: str) -> float:
    value = to_si(text, kind, where)
    if not value > 0:
        raise ConfigError(f"{where}: {text!r} must be positive")
    return value


def _frame(frame: dict[str, list[float]]) -> Frame:
    freestream = np.asarray(
        _unit(frame["freestream_at_zero_alpha"], "exports.frame.freestream_at_zero_alpha")
    )
    lift = np.asarray(_unit(frame["lift_at_zero_alpha"], "exports.frame.lift_at_zero_alpha"))
    if abs(freestream @ lift) > _UNIT_TOLERANCE:
        raise ConfigError(
            "exports.frame: freestream_at_zero_alpha and lift_at_zero_alpha must be orthogonal "
            f"(their dot product is {freestream @ lift:.6g})"
        )
    return Frame(tuple(freestream.tolist()), tuple(lift.tolist()))  # type: ignore[arg-type]


def grid_axis(minimum: float, maximum: float, step: float, name: str) -> np.ndarray:
    """minimum, minimum + step, …, maximum; `maximum − minimum` must be a whole number of steps."""
    count = (maximum - minimum) / step
    if step <= 0 or count < 0 or abs(count - round(count)) > 1e-9:
        raise ValueError(
            f"tables.{name}: ({minimum:g} to {maximum:g}) is not a whole number of steps "
            f"of {step:g}"
        )
    return np.round(minimum + step * np.arange(round(count) + 1), 12)
