"""The pipeline's settings: ``config.yaml`` checked against its schema, then converted to SI.

The schema (``tvcaero/data/config.schema.yaml``, package data) rejects unknown keys and wrong types;
this module reads every dimensional value with pint (:mod:`tvcaero.settings.units`) and checks what
a schema cannot: that the frame vectors are orthogonal unit vectors, that the moment centre lies
on the body axis aft of the nose, sizes a vehicle can have. Everything downstream gets plain SI
floats, rounded to 12 significant digits (:func:`_canonical`), so the Snakemake rules can pass
them through ``params:`` and equal quantities in other units (``72 in^2``, ``0.5 ft^2``) give
equal params: nothing reruns. The texts written to the products are derived from those values.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from tvcaero.aero.damping import FinGeometry
from tvcaero.aero.shape import Rocket
from tvcaero.errors import ConfigError
from tvcaero.files import package_data
from tvcaero.settings.cfd import TOTAL as CFD_TOTAL
from tvcaero.settings.cfd import CfdSettings, cfd_of, rocket_of
from tvcaero.settings.configfile import Locator
from tvcaero.settings.units import SI_UNITS, to_si

CONFIG_SCHEMA = package_data("config.schema.yaml")
_UNIT_TOLERANCE = 1e-6
#: Significant digits SI values are rounded to: pint's conversions differ in the last bits
#: (5 ft -> 1.5239999999999998 m, 60 in -> 1.524 m); 12 digits are far finer than any
#: measured size (1 nm in 1 km) and coarser than those bits.
_DIGITS = 12
#: Smallest and largest sizes [SI] a vehicle's reference and geometry values may have: 1 µm to
#: 1000 km and their squares. Outside, the value is a unit or exponent typo; and inside, a
#: coefficient F/(q S_ref), M/(q S_ref d) of any load and pressure a continuum flow has (below
#: 1e20 N or N·m, above 1e-6 Pa) stays far from float overflow (1.8e308) and underflow.
_SIZE_BOUNDS = {"length": (1e-6, 1e6), "area": (1e-12, 1e12)}
#: The moment centre may be off the body axis by this fraction of reference.length.
_AXIS_TOLERANCE = 1e-3
#: Most cells a lookup table may have (Mach × α points): the grid is computed in memory.
MAX_TABLE_CELLS = 10**6

Where = Callable[[str], str]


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
class Geometry:
    """The damping terms' geometry [m]: the fin set, the nose tip (a point of the export's
    coordinates) and x_CG, derived from it and ``reference.moment_center``
    (:func:`_cg_from_nose`)."""

    fins: FinGeometry
    nose_tip: tuple[float, float, float]
    cg_from_nose: float


@dataclass(frozen=True)
class DampingOptions:
    """The choices the corrected damping formulas leave open (``damping`` in config.yaml)."""

    fin_count_factor: bool
    body_interference: bool


@dataclass(frozen=True)
class GridAxis:
    """One axis of the lookup grid: `min`, `min` + `step`, …, `max`."""

    min: float
    max: float
    step: float

    def points(self, name: str) -> np.ndarray:
        """The axis' values (:func:`grid_axis`); `name` (``mach``, ``alpha_deg``) for errors."""
        return grid_axis(self.min, self.max, self.step, name)


@dataclass(frozen=True)
class TableGrid:
    """The Mach × α grid of the lookup tables (``tables`` in config.yaml; α in deg)."""

    alpha_deg: GridAxis
    mach: GridAxis


@dataclass(frozen=True)
class ModelSettings:
    """What the evaluator may be used for (``model`` in config.yaml)."""

    max_mach: float


@dataclass(frozen=True)
class OpenFOAMReference:
    """Fallback reference values of OpenFOAM ``forceCoeffs`` files (config
    ``exports.openfoam.reference_values``), in SI, under the function object's own names:
    density [kg/m³], speed [m/s], area [m²], length [m], centre [m] and unit directions; each
    is used only where neither the file's header nor the case's ``system/`` dictionary has it."""

    rhoInf: float | None = None
    magUInf: float | None = None
    Aref: float | None = None
    lRef: float | None = None
    CofR: tuple[float, float, float] | None = None
    liftDir: tuple[float, float, float] | None = None
    dragDir: tuple[float, float, float] | None = None
    pitchAxis: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class OpenFOAMSettings:
    """How OpenFOAM cases are read (config ``exports.openfoam``): the function object to read
    where a case has several (None: the case's only one), and the fallback reference values."""

    function_object: str | None = None
    reference_values: OpenFOAMReference = OpenFOAMReference()


@dataclass(frozen=True)
class FitModels:
    """The model fitted to each coefficient (config ``fit.models``): a key of
    :data:`tvcaero.aero.models.CANDIDATES` or a checked user expression."""

    CL: str = "paper"
    CD: str = "paper"
    CM: str = "paper"


@dataclass(frozen=True)
class QualityPolicy:
    """What a fit must achieve to be published (``fit.quality`` in config.yaml): a mean
    relative error of at most `max_mre_percent` [%]; above it the run stops (`on_failure`
    ``stop``) or publishes the fit flagged (``warn``)."""

    max_mre_percent: float
    on_failure: str
    #: The probability that a run on clean data stops at the per-case outlier test (a
    #: Bonferroni bound over every case tested; :mod:`tvcaero.fit.quality`).
    outlier_false_alarm: float = 0.005


@dataclass(frozen=True)
class FitSettings:
    """How the models are fitted and judged (``fit`` in config.yaml): the quality gate, the
    largest |α| [deg] a case may have (the models' small-angle domain; the manifest refuses a
    case beyond it) and the model of each coefficient."""

    quality: QualityPolicy
    max_alpha_deg: float
    models: FitModels = FitModels()
    #: The selection rule (config ``fit.selection.min_delta_aicc``): another candidate replaces
    #: the configured model only with an AICc lower by more than this and a lower exact
    #: leave-one-out MRE (:func:`tvcaero.fit.comparison.select`).
    min_delta_aicc: float = 2.0
    #: The model-form term of the prediction band [%] (config ``fit.model_form_percent``),
    #: growing outside the fitted range (:class:`tvcaero.fit.uncertainty.Prediction`).
    model_form_percent: float = 0.0


@dataclass(frozen=True)
class Settings:
    """Everything the pipeline reads from ``config.yaml``, in SI units."""

    manifest: str
    allow_outside: bool
    report_files_pattern: str
    half_domain: bool
    frame: Frame
    freestream: Freestream
    reference: Reference
    geometry: Geometry
    damping: DampingOptions
    report_definitions: dict[str, ReportDefinition]
    fluent_reference: FluentReference | None
    convergence: ConvergencePolicy
    tables: TableGrid
    model: ModelSettings
    fit: FitSettings
    #: ``exports.su2.config``: each SU2 history's cfg, from the history's folder (None: found
    #: beside it, :func:`tvcaero.cases.readers.su2_config.config_of`).
    su2_config: str | None = None
    openfoam: OpenFOAMSettings = OpenFOAMSettings()
    #: The rocket's shape (``geometry.body`` and the fins), None without ``geometry.body``.
    rocket: Rocket | None = None
    #: The OpenFOAM run matrix (the ``cfd`` block), None without it.
    cfd: CfdSettings | None = None

    @property
    def reduction(self) -> ReductionSettings:
        """What reducing a case needs (the reduce rule's settings param)."""
        return ReductionSettings(
            half_domain=self.half_domain,
            frame=self.frame,
            reference=self.reference,
            report_files_pattern=self.report_files_pattern,
            report_definitions=self.report_definitions,
            fluent_reference=self.fluent_reference,
            convergence=self.convergence,
            openfoam=self.openfoam,
        )

    @property
    def products(self) -> ProductSettings:
        """What the fit and the products take (the fit rule's one settings param,
        :mod:`tvcaero.settings.params`)."""
        return ProductSettings(
            reduction=self.reduction,
            geometry=self.geometry,
            damping=self.damping,
            model=self.model,
            fit=self.fit,
            tables=self.tables,
        )


# --- the reduction's settings ----------------------------------------------------------------


@dataclass(frozen=True)
class ReportDefinition:
    """What one report-file column measured (config ``report_definitions``), in SI.

    A force is along the unit vector `direction`, or along the wind axis `wind_axis`
    (``wind_drag`` or ``wind_lift``, resolved at each case's α); a moment is about the unit
    vector `axis` through `center` [m]. `coefficient`: Fluent wrote it divided by its reference
    values (:class:`FluentReference`).
    """

    kind: str  # "force" or "moment"
    coefficient: bool
    direction: tuple[float, float, float] | None = None
    wind_axis: str | None = None
    axis: tuple[float, float, float] | None = None
    center: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class FluentReference:
    """Fluent's reference values (config ``fluent_reference_values``), which its coefficient
    report definitions are divided by: area [m²], length [m], density [kg/m³], velocity [m/s]."""

    area: float
    length: float
    density: float
    velocity: float

    @property
    def force(self) -> float:
        """½·ρ·V²·S [N], the force of coefficient 1 (Fluent's definition of its coefficients)."""
        return 0.5 * self.density * self.velocity**2 * self.area


@dataclass(frozen=True)
class ConvergencePolicy:
    """The window of report-file histories (last `window` samples) and the check on it: a drift
    above `max_relative_drift` stops the run (`on_failure` ``stop``) or is flagged (``warn``)."""

    window: int
    max_relative_drift: float
    on_failure: str


@dataclass(frozen=True)
class ReductionSettings:
    """Everything reducing a case takes from ``config.yaml``: the frame, the reference values,
    whether the exports are of a half model, and how report files are found and read."""

    half_domain: bool
    frame: Frame
    reference: Reference
    report_files_pattern: str
    report_definitions: dict[str, ReportDefinition]
    fluent_reference: FluentReference | None
    convergence: ConvergencePolicy
    openfoam: OpenFOAMSettings = OpenFOAMSettings()


@dataclass(frozen=True)
class ProductSettings:
    """Everything the steps take from ``config.yaml``: how a case is reduced, the fin
    geometry and damping options, the models, the fit's settings and quality gates
    (:mod:`tvcaero.fit.quality`), and the lookup tables' grid."""

    reduction: ReductionSettings
    geometry: Geometry
    damping: DampingOptions
    model: ModelSettings
    fit: FitSettings
    tables: TableGrid


def validate_config(config: dict[str, Any], at: Where = str) -> None:
    """Check `config` against the schema (filling its defaults), raising :class:`ConfigError`
    that lists every problem with its key path (prefixed by `at` with its file and line)."""
    import jsonschema
    import yaml

    schema = yaml.safe_load(CONFIG_SCHEMA.read_text())
    validator = _filling_defaults(jsonschema.Draft202012Validator)(schema)
    problems = sorted(validator.iter_errors(config), key=lambda e: list(map(str, e.path)))
    if problems:
        lines = [f"  - {at(_dotted(e.path)) or '(top level)'}: {e.message}" for e in problems]
        raise ConfigError(
            f"the config does not match tvcaero's {CONFIG_SCHEMA.name}:\n" + "\n".join(lines)
        )


def _dotted(path: Sequence[str | int]) -> str:
    """A jsonschema error path as a key path: ``reference.moment_center[1]``."""
    return "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in path).lstrip(".")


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


def load_settings(config: dict[str, Any], locator: Locator | None = None) -> Settings:
    """Validate `config` (the merged config files, :func:`tvcaero.settings.configfile.read_config`)
    and convert it to :class:`Settings`; `locator` gives the file and line of each key for the
    messages."""
    at = (locator or Locator()).at
    _refuse_cg_from_nose(config, at)
    validate_config(config, at)
    exports, freestream, reference = config["exports"], config["freestream"], config["reference"]
    frame = _frame(exports["frame"], at)
    length = _size(reference["length"], "length", at("reference.length"))
    center = _point(reference["moment_center"], at("reference.moment_center"))
    fins, nose_tip = _geometry(config["geometry"], config["damping"], at)
    rocket = rocket_of(config["geometry"], fins, at)
    cg_from_nose = _cg_from_nose(nose_tip, center, frame, length, at)
    area = _size(reference["area"], "area", at("reference.area"))
    cfd = cfd_of(config.get("cfd"), rocket, at)
    openfoam = _openfoam(exports.get("openfoam", {}), at)
    if cfd is not None and openfoam.function_object is None:  # the set-up's whole-rocket one
        openfoam = dataclasses.replace(openfoam, function_object=CFD_TOTAL)
    return Settings(
        manifest=exports["manifest"],
        allow_outside=exports["allow_outside"],
        report_files_pattern=exports["report_files"]["pattern"],
        half_domain=exports["half_domain"],
        frame=frame,
        freestream=Freestream(
            pressure=_positive(freestream["pressure"], "pressure", at("freestream.pressure")),
            temperature=_positive(
                freestream["temperature"], "temperature", at("freestream.temperature")
            ),
            gamma=float(freestream["gamma"]),
            gas_constant=_positive(
                freestream["gas_constant"], "specific_gas_constant", at("freestream.gas_constant")
            ),
        ),
        reference=Reference(area=area, length=length, moment_center=center),
        geometry=Geometry(fins=fins, nose_tip=nose_tip, cg_from_nose=cg_from_nose),
        damping=DampingOptions(**config["damping"]),
        report_definitions=_report_definitions(config["report_definitions"], at),
        fluent_reference=_fluent_reference(config, at),
        convergence=_convergence(config["convergence"]),
        tables=_tables(config["tables"], config["model"]["max_mach"], at),
        model=ModelSettings(max_mach=float(config["model"]["max_mach"])),
        su2_config=exports["su2"].get("config"),
        openfoam=openfoam,
        fit=_fit(config["fit"], at),
        rocket=rocket,
        cfd=cfd,
    )


def _fit_models(models: dict[str, str], at: Where) -> FitModels:
    """config ``fit.models``, each a built-in candidate or an expression that
    :func:`tvcaero.aero.expression.parse` accepts and asteval reads the same way."""
    from tvcaero.aero.expression import asteval_clashes
    from tvcaero.aero.models import CANDIDATES, resolve

    for name, choice in models.items():
        if choice in CANDIDATES[name]:
            continue
        try:
            clashes = asteval_clashes(resolve(name, choice).function)
        except ValueError as e:
            raise ConfigError(
                f"{at(f'fit.models.{name}')}: {choice!r} is neither a built-in model of {name} "
                f"({', '.join(CANDIDATES[name])}) nor a usable expression: {e}. An expression "
                "uses alpha [deg], mach, numbers, + - * / **, the functions sqrt abs exp log sin "
                "cos tan arctan and pi; any other name is a fitted parameter"
            ) from None
        if clashes:
            raise ConfigError(
                f"{at(f'fit.models.{name}')}: the parameter name(s) {', '.join(clashes)} of "
                f"{choice!r} are predefined by the fit's expression evaluator (asteval); "
                "rename them (for example A, B, C, k1)"
            )
    return FitModels(**models)


def _canonical(value: float) -> float:
    """`value` rounded to :data:`_DIGITS` significant digits, without a negative zero."""
    return float(f"{value:.{_DIGITS}g}") + 0.0


def _si(text: object, kind: str, where: str) -> float:
    """`text` in SI, canonical (:func:`_canonical`)."""
    return _canonical(to_si(text, kind, where))


def _text(value: float, unit: str) -> str:
    """The one spelling of an SI value in the products (``0.04645152 m^2``)."""
    return f"{value:.{_DIGITS}g} {unit}"


def _size(text: object, kind: str, where: str, may_be_zero: bool = False) -> float:
    """A length or area in SI: positive (or zero if it `may_be_zero`), within
    :data:`_SIZE_BOUNDS`."""
    value = _si(text, kind, where)
    if value < 0 or (value == 0 and not may_be_zero):
        raise ConfigError(f"{where}: {text!r} must be positive")
    low, high = _SIZE_BOUNDS[kind]
    if value != 0 and not low <= value <= high:
        raise ConfigError(
            f"{where}: {text!r} is {_text(value, SI_UNITS[kind])}, outside the "
            f"{_text(low, SI_UNITS[kind])} to {_text(high, SI_UNITS[kind])} a vehicle's "
            "sizes have (a unit or exponent typo?)"
        )
    return value


def _point(texts: list[str], where: str) -> tuple[float, float, float]:
    """A point of the export's coordinates in m, each coordinate within ±1000 km."""
    point = tuple(_si(c, "length", f"{where}[{i}]") for i, c in enumerate(texts))
    high = _SIZE_BOUNDS["length"][1]
    if any(abs(c) > high for c in point):
        raise ConfigError(f"{where}: {list(texts)} lies more than {high:g} m from the origin")
    return point  # type: ignore[return-value]


def _cg_from_nose(
    nose_tip: tuple[float, float, float],
    center: tuple[float, ...],
    frame: Frame,
    length: float,
    at: Where,
) -> float:
    """x_CG: the distance from the nose tip aft to the moment centre along the body axis, the
    freestream direction at α = 0 (the nose points against it). The centre must lie on that
    axis (within :data:`_AXIS_TOLERANCE` · d), aft of the nose."""
    axis = np.asarray(frame.freestream)
    offset = np.subtract(center, nose_tip)
    x_cg = _canonical(float(offset @ axis))
    off_axis = float(np.linalg.norm(offset - x_cg * axis))
    tolerance = _AXIS_TOLERANCE * length
    point = f"the moment centre {[_text(c, 'm') for c in center]}"
    if off_axis > tolerance:
        raise ConfigError(
            f"{at('reference.moment_center')}: {point} is {off_axis:.4g} m off the body axis "
            "(the line through geometry.nose_tip along exports.frame.freestream_at_zero_alpha; "
            f"at most {tolerance:.3g} m, {_AXIS_TOLERANCE:g} of reference.length): the damping "
            "terms take the CG on the axis; correct the moment centre or the nose tip"
        )
    if x_cg <= 0:
        raise ConfigError(
            f"{at('reference.moment_center')}: {point} is {-x_cg + 0.0:.4g} m ahead of "
            "geometry.nose_tip (along exports.frame.freestream_at_zero_alpha, which runs from "
            "the nose aft): the CG lies aft of the nose tip; correct one of them"
        )
    return x_cg


def _refuse_cg_from_nose(config: dict[str, Any], at: Where) -> None:
    """geometry.cg_from_nose (before nose_tip) could contradict reference.moment_center: refuse
    it and say which nose_tip gives the same x_CG."""
    geometry = config.get("geometry")
    if not isinstance(geometry, dict) or "cg_from_nose" not in geometry:
        return
    message = (
        f"{at('geometry.cg_from_nose')}: geometry.cg_from_nose is replaced by geometry.nose_tip, "
        "the nose tip in the export's coordinates (x_CG is derived from it and "
        "reference.moment_center, so the two cannot contradict each other): write "
    )
    try:
        center = np.array(
            [
                _si(c, "length", "reference.moment_center")
                for c in config["reference"]["moment_center"]
            ]
        )
        axis = np.asarray(config["exports"]["frame"]["freestream_at_zero_alpha"], dtype=float)
        cg = _si(geometry["cg_from_nose"], "length", "geometry.cg_from_nose")
        nose = center - cg * axis / np.linalg.norm(axis)
    except (ConfigError, KeyError, TypeError, ValueError):  # the rest is not valid yet either
        raise ConfigError(
            message + "nose_tip = reference.moment_center - cg_from_nose * "
            "exports.frame.freestream_at_zero_alpha, and remove cg_from_nose"
        ) from None
    tip = ", ".join(_text(_canonical(c), "m") for c in nose)
    raise ConfigError(
        message + f"nose_tip: [{tip}] instead of cg_from_nose: {geometry['cg_from_nose']}"
    )


def _tables(tables: dict[str, dict[str, float]], max_mach: float, at: Where) -> TableGrid:
    """The lookup-table grid, checked: whole numbers of steps, Mach in [0, model.max_mach], at most
    :data:`MAX_TABLE_CELLS` cells."""
    counts = {}
    for name, axis in tables.items():
        try:
            counts[name] = grid_points(axis["min"], axis["max"], axis["step"], at(f"tables.{name}"))
        except ValueError as e:
            raise ConfigError(str(e)) from e
    if tables["mach"]["max"] > max_mach or tables["mach"]["min"] < 0:
        raise ConfigError(
            f"{at('tables.mach')}: the grid ({tables['mach']['min']:g} to "
            f"{tables['mach']['max']:g}) must lie in [0, model.max_mach = {max_mach:g}]: lower "
            "tables.mach.max, or raise model.max_mach (below 1: the model is subsonic)"
        )
    cells = counts["mach"] * counts["alpha_deg"]
    if cells > MAX_TABLE_CELLS:
        raise ConfigError(
            f"{at('tables')}: the lookup grid has {counts['mach']:,} Mach x "
            f"{counts['alpha_deg']:,} alpha = {cells:,} cells, more than {MAX_TABLE_CELLS:,}: "
            "use larger steps or smaller ranges"
        )
    alpha, mach = (
        GridAxis(**{k: float(v) for k, v in tables[name].items()}) for name in ("alpha_deg", "mach")
    )
    return TableGrid(alpha_deg=alpha, mach=mach)


def _report_definitions(
    definitions: dict[str, dict[str, Any]], at: Where
) -> dict[str, ReportDefinition]:
    """Each definition with its vectors as unit vectors and its centre in m."""
    converted = {}
    for name, definition in sorted(definitions.items()):
        where = at(f"report_definitions.{name}")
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
        coefficient = kind.endswith("_coefficient")
        if is_force:
            direction = definition["direction"]
            converted[name] = (
                ReportDefinition("force", coefficient, wind_axis=direction)
                if isinstance(direction, str)
                else ReportDefinition(
                    "force", coefficient, direction=_unit(direction, f"{where}.direction")
                )
            )
        else:
            converted[name] = ReportDefinition(
                "moment",
                coefficient,
                axis=_unit(definition["axis"], f"{where}.axis"),
                center=_point(definition["center"], f"{where}.center"),
            )
    return converted


def _fluent_reference(config: dict[str, Any], at: Where) -> FluentReference | None:
    values = config.get("fluent_reference_values")
    coefficients = [
        n for n, d in config["report_definitions"].items() if d["kind"].endswith("_coefficient")
    ]
    if values is None:
        if coefficients:
            raise ConfigError(
                f"{at('report_definitions')}: {coefficients} are coefficients: give "
                "fluent_reference_values (area, length, density, velocity), the values Fluent "
                "normalised them with"
            )
        return None
    sizes = {"area": _size, "length": _size, "density": _positive, "velocity": _positive}
    return FluentReference(
        **{k: read(values[k], k, at(f"fluent_reference_values.{k}")) for k, read in sizes.items()}
    )


#: The kind of each scalar of exports.openfoam.reference_values (for its unit).
_OPENFOAM_SCALARS = {"rhoInf": "density", "magUInf": "velocity", "Aref": "area", "lRef": "length"}


def _openfoam(section: dict[str, Any], at: Where) -> OpenFOAMSettings:
    """exports.openfoam in SI: the scalars through pint, CofR a point, directions unit vectors."""
    given = section.get("reference_values", {})
    where = "exports.openfoam.reference_values"
    values: dict[str, Any] = {
        key: _positive(given[key], kind, at(f"{where}.{key}"))
        for key, kind in _OPENFOAM_SCALARS.items()
        if key in given
    }
    if "CofR" in given:
        values["CofR"] = _point(given["CofR"], at(f"{where}.CofR"))
    for key in ("liftDir", "dragDir", "pitchAxis"):
        if key in given:
            values[key] = _unit(given[key], at(f"{where}.{key}"))
    return OpenFOAMSettings(section.get("function_object"), OpenFOAMReference(**values))


def _convergence(convergence: dict[str, Any]) -> ConvergencePolicy:
    return ConvergencePolicy(
        window=int(convergence["window"]),
        max_relative_drift=float(convergence["max_relative_drift"]),
        on_failure=str(convergence["on_failure"]),
    )


def _fit(fit: dict[str, Any], at: Where) -> FitSettings:
    quality = fit["quality"]
    return FitSettings(
        quality=QualityPolicy(
            max_mre_percent=float(quality["max_mre_percent"]),
            on_failure=str(quality["on_failure"]),
            outlier_false_alarm=float(quality["outlier_false_alarm"]),
        ),
        max_alpha_deg=float(fit["max_alpha_deg"]),
        models=_fit_models(fit["models"], at),
        min_delta_aicc=float(fit["selection"]["min_delta_aicc"]),
        model_form_percent=float(fit["model_form_percent"]),
    )


def _unit(vector: list[float], where: str) -> tuple[float, float, float]:
    """`vector` as a tuple of floats, checked to be a unit vector."""
    array = unit_vector(
        vector,
        _UNIT_TOLERANCE,
        lambda length: ConfigError(
            f"{where}: {list(vector)} is not a unit vector (its length is {length:.6g}); "
            "give a unit vector"
        ),
    )
    return tuple(array.tolist())  # type: ignore[return-value]


def unit_vector(
    vector: Sequence[float], tolerance: float, problem: Callable[[float], Exception]
) -> np.ndarray:
    """`vector` as a float array, checked to have length 1 within `tolerance` (else raises
    ``problem(length)``). The one unit-vector check, for config vectors and export vectors."""
    array = np.asarray(vector, dtype=float)
    length = float(np.linalg.norm(array))
    if abs(length - 1) > tolerance:
        raise problem(length)
    return array


#: Geometry lengths and whether each may be zero.
_GEOMETRY_LENGTHS = {
    "root_chord": False,
    "tip_chord": True,
    "span": False,
    "leading_edge_sweep_length": True,
    "body_radius_at_fins": False,
    "fin_trailing_edge_from_nose": False,
}


def _geometry(
    geometry: dict[str, Any], damping: dict[str, bool], at: Where
) -> tuple[FinGeometry, tuple[float, float, float]]:
    """The fin set of the geometry section in SI [m], checked for lengths a fin set can have,
    and ``nose_tip``, a point of the export's coordinates (``cg_from_nose`` is derived from it
    by the caller)."""
    values: dict[str, Any] = {"fin_count": geometry["fin_count"]}
    for key, may_be_zero in _GEOMETRY_LENGTHS.items():
        values[key] = _size(geometry[key], "length", at(f"geometry.{key}"), may_be_zero)
    nose_tip = _point(geometry["nose_tip"], at("geometry.nose_tip"))
    if values["fin_trailing_edge_from_nose"] < values["root_chord"]:
        raise ConfigError(
            f"{at('geometry.fin_trailing_edge_from_nose')} must be at least the root chord: "
            "the fin's root leading edge would be ahead of the nose tip"
        )
    if damping["fin_count_factor"] and values["fin_count"] < 3:
        raise ConfigError(
            f"{at('geometry.fin_count')} = {values['fin_count']}: the N/2 rule of "
            "damping.fin_count_factor holds for 3 or more equally spaced fins; set "
            "damping.fin_count_factor: false and check the slope for your layout"
        )
    return FinGeometry(**values), nose_tip


def _positive(text: object, kind: str, where: str) -> float:
    value = _si(text, kind, where)
    if not value > 0:
        raise ConfigError(f"{where}: {text!r} must be positive")
    return value


def _frame(frame: dict[str, list[float]], at: Where) -> Frame:
    names = ("freestream_at_zero_alpha", "lift_at_zero_alpha")
    freestream, lift = (
        np.asarray(_unit(frame[name], at(f"exports.frame.{name}"))) for name in names
    )
    if abs(freestream @ lift) > _UNIT_TOLERANCE:
        raise ConfigError(
            f"{at('exports.frame')}: freestream_at_zero_alpha and lift_at_zero_alpha must be "
            f"orthogonal (their dot product is {freestream @ lift:.6g})"
        )
    return Frame(tuple(freestream.tolist()), tuple(lift.tolist()))  # type: ignore[arg-type]


def grid_points(minimum: float, maximum: float, step: float, where: str) -> int:
    """How many points minimum, minimum + step, …, maximum has; `maximum − minimum` must be a
    whole number of steps (`where` names the axis in the message)."""
    count = (maximum - minimum) / step if step > 0 else -1
    if count < 0 or abs(count - round(count)) > 1e-9:
        raise ValueError(
            f"{where}: ({minimum:g} to {maximum:g}) is not a whole number of steps of {step:g}"
        )
    return round(count) + 1


def grid_axis(minimum: float, maximum: float, step: float, name: str) -> np.ndarray:
    """minimum, minimum + step, …, maximum (:func:`grid_points` of them)."""
    count = grid_points(minimum, maximum, step, f"tables.{name}")
    return np.round(minimum + step * np.arange(count), 12)
