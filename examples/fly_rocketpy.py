"""Fly the example vehicle in RocketPy with tvcaero's aerodynamic model and plot the trajectory.

    python examples/fly_rocketpy.py [output.png] [--coefficients fits/coefficients.json]
                                    [--wind 0]

Needs the optional extra: ``pip install -e '.[rocketpy]'`` (without it, the script says so).
The vehicle is ``examples/data/vehicle.yaml`` with the made-up motor
``examples/data/thrust_curve.csv`` (see ``examples/data/README.md``); its only aerodynamics is
the tvcaero surface (:mod:`tvcaero.export.rocketpy`), placed at the centre of dry mass;
RocketPy's own drag curves are zero. The atmosphere is the ICAO standard atmosphere the model
uses, with an optional constant wind from the west. The flight ends at apogee. The plot
(altitude, Mach number and angle of attack against time, with the stretches outside the
model's fitted range marked) is written with matplotlib's Agg backend and no time stamp, so
the same inputs give the same file.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "examples" / "data"
COEFFICIENTS = ROOT / "fits" / "coefficients.json"
NOSE_TIP = 0.0  # the rocket's coordinates: origin at the nose tip, axis from nose to tail


def load_vehicle(path: Path = DATA / "vehicle.yaml") -> dict[str, Any]:
    """The vehicle's mass properties, with the thrust curve's path made absolute."""
    vehicle = yaml.safe_load(path.read_text())
    vehicle["motor"]["thrust_curve"] = str(path.parent / vehicle["motor"]["thrust_curve"])
    return vehicle


def build_environment(wind_u: Any = 0.0, wind_v: Any = 0.0):
    """Sea level, ICAO standard atmosphere, the given wind (east, north components [m/s])."""
    from rocketpy import Environment

    from tvcaero.export.rocketpy import set_icao_atmosphere

    environment = Environment(latitude=0.0, longitude=0.0, elevation=0.0)
    set_icao_atmosphere(environment, wind_u=wind_u, wind_v=wind_v)
    return environment


def build_rocket(vehicle: dict[str, Any], coefficients: str | Path = COEFFICIENTS):
    """The RocketPy rocket of `vehicle` with the tvcaero surface as its only aerodynamics.

    Returns (rocket, surface). No nose cone, fins or tail; both drag curves are 0 (the surface
    carries the wind-axis drag); rail buttons for the launch."""
    from rocketpy import Rocket, SolidMotor

    from tvcaero.export.rocketpy import add_to_rocket

    spec, grains = vehicle["motor"], vehicle["motor"]["grains"]
    motor = SolidMotor(
        thrust_source=spec["thrust_curve"],
        dry_mass=spec["dry_mass"],
        dry_inertia=tuple(spec["dry_inertia"]),
        nozzle_radius=spec["nozzle_radius"],
        throat_radius=spec["throat_radius"],
        grain_number=grains["number"],
        grain_density=grains["density"],
        grain_outer_radius=grains["outer_radius"],
        grain_initial_inner_radius=grains["initial_inner_radius"],
        grain_initial_height=grains["initial_height"],
        grain_separation=grains["separation"],
        grains_center_of_mass_position=grains["center_of_mass_from_nozzle"],
        center_of_dry_mass_position=spec["center_of_dry_mass_from_nozzle"],
        nozzle_position=0.0,
        coordinate_system_orientation="nozzle_to_combustion_chamber",
    )
    airframe = vehicle["rocket_without_motor"]
    rocket = Rocket(
        radius=vehicle["radius"],
        mass=airframe["mass"],
        inertia=tuple(airframe["inertia"]),
        power_off_drag=0,
        power_on_drag=0,
        center_of_mass_without_motor=airframe["center_of_mass_from_nose"],
        coordinate_system_orientation="nose_to_tail",
    )
    rocket.add_motor(motor, position=NOSE_TIP + spec["nozzle_from_nose"])
    buttons = vehicle["rail_buttons_from_nose"]
    rocket.set_rail_buttons(
        upper_button_position=NOSE_TIP + buttons["upper"],
        lower_button_position=NOSE_TIP + buttons["lower"],
    )
    surface = add_to_rocket(rocket, coefficients, nose_tip_position=NOSE_TIP)
    return rocket, surface


def fly(rocket, environment, vehicle: dict[str, Any], **options):
    """A RocketPy ``Flight`` from the vehicle's launch rail to apogee."""
    from rocketpy import Flight

    launch = vehicle["launch"]
    settings = {"terminate_on_apogee": True, "max_time_step": 0.05, "rtol": 1e-6} | options
    return Flight(
        rocket=rocket,
        environment=environment,
        rail_length=launch["rail_length"],
        inclination=launch["inclination_deg"],
        heading=launch["heading_deg"],
        **settings,
    )


def outside_intervals(time, mach, alpha_deg, validity: dict) -> list[tuple[float, float]]:
    """The (start, end) times [s] of the stretches where the flight is outside the model's
    fitted range (`validity` of the coefficients file: Mach below its min or above its max,
    or |α| above its max): there the model is extrapolated."""
    import numpy as np

    outside = (
        (mach < validity["mach"]["min"])
        | (mach > validity["mach"]["max"])
        | (np.abs(alpha_deg) > validity["alpha_deg"]["max"])
    )
    edges = np.flatnonzero(np.diff(np.concatenate([[False], outside, [False]]).astype(int)))
    return [(float(time[a]), float(time[min(b, len(time) - 1)])) for a, b in edges.reshape(-1, 2)]


def plot_trajectory(flight, path: Path, validity: dict | None = None) -> None:
    """Altitude above the pad, Mach number and angle of attack against time, as a PNG; with
    `validity` (the coefficients file's fitted range) the fitted Mach and α bands are shaded
    and the stretches where the flight leaves them are marked in red on every panel."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    time = np.asarray(flight.time, dtype=float)
    series = {
        "altitude": np.asarray(flight.z(time), dtype=float) - flight.env.elevation,
        "mach": np.asarray(flight.mach_number(time), dtype=float),
        "alpha": np.asarray(flight.angle_of_attack(time), dtype=float),
    }
    # at rest on the pad the flow has no direction (RocketPy reports 90°): α from rail exit
    series["alpha"][time < flight.out_of_rail_time] = np.nan
    title = (
        "RocketPy with tvcaero aerodynamics\n"
        f"apogee {flight.apogee - flight.env.elevation:.0f} m at {flight.apogee_time:.1f} s, "
        f"max Mach {flight.max_mach_number:.3f}"
    )
    figure = draw_trajectory(time, series, flight.rocket.motor.burn_out_time, title, validity)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=120, metadata={"Software": None})
    plt.close(figure)


def draw_trajectory(time, series: dict, burnout: float, title: str, validity: dict | None):
    """The figure of :func:`plot_trajectory` from the sampled `series` (``altitude`` [m],
    ``mach``, ``alpha`` [deg, NaN where undefined] at `time` [s])."""
    import matplotlib.pyplot as plt

    figure, (top, middle, bottom) = plt.subplots(
        3, 1, sharex=True, figsize=(7.0, 7.5), layout="constrained"
    )
    top.plot(time, series["altitude"], color="C0")
    top.set_ylabel("Altitude above the pad (m)")
    top.set_title(title, fontsize=11)
    middle.plot(time, series["mach"], color="C1")
    middle.set_ylabel("Mach number")
    bottom.plot(time, series["alpha"], color="C2")
    bottom.set_ylabel("Angle of attack α (deg)")
    bottom.set_xlabel("Time (s)")
    if validity is not None:
        middle.axhspan(validity["mach"]["min"], validity["mach"]["max"], color="C1", alpha=0.1)
        bottom.axhspan(0.0, validity["alpha_deg"]["max"], color="C2", alpha=0.1)
        spans = outside_intervals(time, series["mach"], series["alpha"], validity)
        for axis in (top, middle, bottom):
            for start, end in spans:
                axis.axvspan(start, end, color="tab:red", alpha=0.12, linewidth=0)
        handles = [
            plt.Rectangle((0, 0), 1, 1, color="C1", alpha=0.1),
            plt.Rectangle((0, 0), 1, 1, color="C2", alpha=0.1),
            plt.Rectangle((0, 0), 1, 1, color="tab:red", alpha=0.12),
        ]
        labels = ["fitted Mach range", "fitted α range", "outside it: model extrapolated"]
        figure.legend(handles, labels, loc="outside lower center", ncols=3, frameon=False)
    for axis in (top, middle, bottom):
        axis.axvline(burnout, color="0.5", linestyle="--", linewidth=0.8)
        axis.grid(True, linewidth=0.4)
    top.annotate("burnout", (burnout, 0.0), xytext=(4, 4), textcoords="offset points")
    return figure


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "output", nargs="?", type=Path, default=ROOT / "examples" / "trajectory.png"
    )
    parser.add_argument("--coefficients", type=Path, default=COEFFICIENTS)
    parser.add_argument("--wind", type=float, default=0.0, help="wind toward the east [m/s]")
    args = parser.parse_args(argv)

    from tvcaero.errors import TvcaeroError
    from tvcaero.model.evaluator import ExtrapolationWarning

    try:
        import rocketpy  # noqa: F401
    except ImportError as error:
        print(
            f"error: this example needs RocketPy ({error}); install the optional extra with\n"
            f"    pip install -e '.[rocketpy]'",
            file=sys.stderr,
        )
        return 1
    try:
        vehicle = load_vehicle()
        rocket, surface = build_rocket(vehicle, args.coefficients)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ExtrapolationWarning)
            flight = fly(rocket, build_environment(wind_u=args.wind), vehicle)
    except TvcaeroError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    for message in sorted({str(w.message) for w in caught if w.category is ExtrapolationWarning}):
        print(f"note: {message}")
    plot_trajectory(flight, args.output, surface.model.document["validity"])
    print(
        f"apogee {flight.apogee - flight.env.elevation:.1f} m above the pad at "
        f"{flight.apogee_time:.2f} s; max Mach {flight.max_mach_number:.4f} at "
        f"{flight.max_mach_number_time:.2f} s; rail exit {flight.out_of_rail_velocity:.1f} m/s"
    )
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
