"""The premises of the Monte Carlo flight's speed devices (tvcaero.control.speed): a gated
channel holds the values it would compute, and a system loaded by reference is the system
inline. Each test flies the device's flight and the same flight without the device and
requires the same records, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import ROOT
from tvcaero import AeroModel
from tvcaero.export.vehicle import read_vehicle

jsbsim = pytest.importorskip("jsbsim")
pytest.importorskip("control")

from tvcaero.control import closed_loop, fcs, flight, montecarlo  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::tvcaero.model.evaluator.ExtrapolationWarning")

COEFFICIENTS = ROOT / "fits" / "coefficients.json"
VEHICLE = ROOT / "examples" / "data" / "vehicle.yaml"
CONFIG = montecarlo.MonteCarloConfig()
GATES = ("wind", "controller")


def _plan(directory):
    return closed_loop.plan(
        AeroModel.from_json(COEFFICIENTS), read_vehicle(VEHICLE), directory, str(COEFFICIENTS)
    )


def _rows(model):
    """Two Monte Carlo rows: one whose gust has passed before the vehicle climbs through the
    shear's 1000 ft ceiling (about 2.5 s), one whose gust comes after (the wind's gate then
    closes at the gust's end)."""
    early = late = None
    for index in range(200):
        row, drawn = montecarlo.draw(model, CONFIG.seed, index, CONFIG.dispersions)
        end = row["gust_onset_s"] + 2 * row["gust_half_duration_s"]
        if early is None and end < 2.0:
            early = (row, drawn)
        if late is None and end > 6.0:
            late = (row, drawn)
    assert early is not None and late is not None
    return early, late


def _flown(p, row, drawn):
    """The record of `row`'s flight under plan `p`, and its gates' run properties after it
    (each 0 once its channel stopped running)."""
    with montecarlo.row_flight(p, row, "test", CONFIG.roughness, model=drawn) as (s, _):
        record = flight.fly(s)
        fdm = flight.start(s.root, s.name)
        while fdm.get_sim_time() < 10.0:
            fdm.run()
        gates = {g: fdm.get_property_value(f"fcs/tvcaero/gates/{g}-run") for g in GATES}
    return record, gates


def _same(a: flight.Record, b: flight.Record) -> None:
    assert a.columns.keys() == b.columns.keys()
    for key in a.columns:
        assert np.array_equal(a.columns[key], b.columns[key], equal_nan=True), key


@pytest.fixture(scope="module")
def devices(tmp_path_factory):
    """The plan as the Monte Carlo flies it (gated systems, the controller by reference)."""
    return _plan(tmp_path_factory.mktemp("devices"))


def test_gated_channels_hold_what_they_would_compute(devices, tmp_path, monkeypatch):
    """The wind and the controller gated (their channels stopped: the gates read 0 by 10 s)
    fly the same records as ungated, for a gust before and after the climb through the
    wind's ceiling: the premise of speed.gate (a stopped channel's held outputs are the
    constants it would compute)."""
    rows = _rows(devices.model)
    gated = [_flown(devices, row, drawn) for row, drawn in rows]
    monkeypatch.setattr(fcs, "gate", lambda *args, **kwargs: None)  # the plan's and the wind's
    ungated = _plan(tmp_path)
    for (record, gates), (row, drawn) in zip(gated, rows, strict=True):
        assert gates == {"wind": 0.0, "controller": 0.0}
        _same(record, _flown(ungated, row, drawn)[0])


def test_system_by_reference_is_the_system_inline(devices, tmp_path, monkeypatch):
    """A flight whose controller is loaded from its file (speed.shared_system) flies the
    records of the same flight with the controller inline in the aircraft file."""
    monkeypatch.setattr(closed_loop, "shared_system", lambda system, path: system)
    inline = _plan(tmp_path)
    assert devices.controller.get("file") and inline.controller.get("file") is None
    row, drawn = _rows(devices.model)[0]
    _same(_flown(devices, row, drawn)[0], _flown(inline, row, drawn)[0])
