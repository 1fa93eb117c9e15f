"""config ``design`` (schema-validated; with ``design.envelope.source: montecarlo`` also
``montecarlo.roughness``) as typed settings: where the envelope comes from, the
feasible region and the design's settings; a ConfigError with the key's file and line for what
the schema cannot check (a range whose ends are reversed, a region beyond the fits' α)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from tvcaero.design.suggest import DesignSettings, Region
from tvcaero.errors import ConfigError


@dataclass(frozen=True)
class EnvelopeSource:
    """Where the envelope comes from: ``flight`` (the closed-loop TVC flight in a crosswind
    [m/s], its powered steps above `min_mach`, weighted as `weighting`), ``montecarlo`` (the
    first `flights` rows of the Monte Carlo's `runs`, re-flown in its wind of surface
    roughness `roughness` [m], None: the Monte Carlo's default; weighted as the flight's,
    each flight an equal share) or ``box`` (α [deg] × Mach)."""

    source: str = "flight"
    crosswind: float = 10.0
    weighting: str = "dynamic_pressure"
    min_mach: float = 0.1
    alpha_deg: tuple[float, float] = (0.0, 10.0)
    mach: tuple[float, float] = (0.2, 0.7)
    flights: int = 5
    runs: str = "fits/montecarlo/runs.csv"
    roughness: float | None = None


@dataclass(frozen=True)
class DesignConfig:
    envelope: EnvelopeSource
    region: Region
    settings: DesignSettings


def _range(values: list[float], where: str) -> tuple[float, float]:
    low, high = (float(v) for v in values)
    if not low < high:
        raise ConfigError(f"{where}: [{low:g}, {high:g}] is not a range (low < high)")
    return low, high


def read_design(config: dict[str, Any], at=str) -> DesignConfig:
    """The :class:`DesignConfig` of a validated config (its ``design`` and
    ``fit.max_alpha_deg``); `at` gives a key's file and line."""
    from tvcaero.settings.units import to_si

    section = config.get("design", {})
    env = section.get("envelope", {})
    feasible = section.get("feasible", {})
    source = env.get("source", "flight")
    roughness = None
    if source == "montecarlo":  # the wind the Monte Carlo's rows were flown in
        from tvcaero.control.montecarlo import read_config as read_montecarlo

        roughness = read_montecarlo(config.get("montecarlo", {}), at).roughness
    envelope = EnvelopeSource(
        source=source,
        crosswind=to_si(
            env.get("crosswind", "10 m/s"), "velocity", at("design.envelope.crosswind")
        ),
        weighting=env.get("weighting", "dynamic_pressure"),
        min_mach=float(env.get("min_mach", 0.1)),
        alpha_deg=_range(env.get("alpha_deg", [0, 10]), at("design.envelope.alpha_deg")),
        mach=_range(env.get("mach", [0.2, 0.7]), at("design.envelope.mach")),
        flights=int(env.get("flights", 5)),
        runs=str(env.get("runs", "fits/montecarlo/runs.csv")),
        roughness=roughness,
    )
    region = Region(
        alpha_deg=_range(feasible.get("alpha_deg", [0.5, 15]), at("design.feasible.alpha_deg")),
        mach=_range(feasible.get("mach", [0.1, 0.9]), at("design.feasible.mach")),
        alpha_step_deg=float(feasible.get("alpha_step_deg", 0.5)),
        mach_step=float(feasible.get("mach_step", 0.05)),
    )
    largest = float(config.get("fit", {}).get("max_alpha_deg", 15))
    if region.alpha_deg[1] > largest:
        raise ConfigError(
            f"{at('design.feasible.alpha_deg')}: {region.alpha_deg[1]:g} deg is beyond "
            f"fit.max_alpha_deg = {largest:g}: such a case could not be fitted"
        )
    defaults = DesignSettings()
    settings = DesignSettings(
        loads=tuple(section.get("loads", defaults.loads)),
        discrepancy_percent=float(section.get("discrepancy_percent", defaults.discrepancy_percent)),
        correlation=tuple(float(x) for x in section.get("correlation", defaults.correlation)),
        scatter_percent=float(section.get("scatter_percent", defaults.scatter_percent)),
        target_half_width_percent=float(
            section.get("target_half_width_percent", defaults.target_half_width_percent)
        ),
        fit_weighting=section.get("fit_weighting", defaults.fit_weighting),
    )
    return DesignConfig(envelope, region, settings)
