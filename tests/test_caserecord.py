"""The typed case record (tvcaero.cases.caserecord): build/cases.json matches its schema and reads
back into the records that wrote it; a damaged file stops with its name, the record and what is
wrong; the JSON form round-trips any record."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tvcaero.cases.caserecord import CaseRecord, WindowSummary, read_records, write_records
from tvcaero.cases.reduce import CaseResult, FlightState
from tvcaero.errors import TvcaeroError

_FINITE = st.floats(allow_nan=False, allow_infinity=False, width=64)
_POSITIVE = st.floats(min_value=1e-6, max_value=1e9)
_SUMMARIES = st.builds(
    WindowSummary,
    name=st.text(min_size=1, max_size=8),
    kind=st.sampled_from(["force", "moment"]),
    mean=_FINITE,
    std=st.floats(min_value=0, max_value=1e9),
    drift=st.floats(min_value=0, max_value=1e9),
    first=st.integers(0, 10**6),
    last=st.integers(0, 10**6),
    samples=st.integers(1, 10**6),
)
_RECORDS = st.builds(
    CaseRecord,
    case=st.text(min_size=1, max_size=12),
    file=st.text(max_size=12),
    sha256=st.text("0123456789abcdef", min_size=64, max_size=64),
    state=st.builds(
        FlightState,
        alpha_deg=_FINITE,
        mach=_POSITIVE,
        pressure=_POSITIVE,
        temperature=_POSITIVE,
        gamma=st.floats(min_value=1.01, max_value=2),
        gas_constant=_POSITIVE,
    ),
    loads=st.builds(
        CaseResult,
        lift=_FINITE,
        drag=_FINITE,
        pitching_moment=_FINITE,
        CL=_FINITE,
        CD=_FINITE,
        CM=_FINITE,
        dynamic_pressure=_POSITIVE,
        density=_POSITIVE,
        velocity=_POSITIVE,
        tables_used=st.lists(st.text(max_size=20), max_size=3).map(tuple),
    ),
    converged=st.booleans(),
    convergence=st.dictionaries(st.text(min_size=1, max_size=8), _SUMMARIES, max_size=3),
    reconstructed=st.booleans(),
)


@settings(deadline=None)  # the first example imports jsonschema
@given(st.lists(_RECORDS, max_size=3))
def test_any_records_written_match_the_schema_and_read_back_equal(tmp_path_factory, records):
    """Any records written to a cases.json validate against data/cases.schema.json and read
    back as the same records, field by field (floats exactly)."""
    path = tmp_path_factory.mktemp("records") / "cases.json"
    write_records(path, records)
    assert read_records(path) == records


def test_the_runs_records_match_the_schema_and_hold_no_histories(finished_run):
    """build/cases.json of the example's run: 18 records, each as its JSON object (re-encoded
    identically), in case order, with the state and loads of fits/cases.csv."""
    import pandas as pd

    path = finished_run / "build" / "cases.json"
    records = read_records(path)
    assert [r.to_json() for r in records] == json.loads(path.read_text())
    assert [r.case for r in records] == sorted(r.case for r in records)
    table = pd.read_csv(finished_run / "fits" / "cases.csv").set_index("case")
    assert len(records) == len(table) == 18
    for record in records:
        row = table.loc[record.case]
        assert (record.state.alpha_deg, record.state.mach) == (row["alpha_deg"], row["mach"])
        assert row["CL"] == pytest.approx(record.loads.CL, rel=1e-12)
        assert row["CM"] == pytest.approx(record.loads.CM, rel=1e-12)
        assert record.convergence == {} and record.converged
    assert "history" not in path.read_text()


@pytest.mark.parametrize(
    ("damage", "where"),
    [
        (lambda data: data[3].pop("CL"), r"data\[3\] must contain \['CL'\]"),
        (lambda data: data[0].update(mach="0.3"), r"data\[0\]\.mach must be number"),
        (lambda data: data[2].update(CL=True), r"data\[2\]\.CL must be number"),
        (lambda data: data[4].update(mach=0), r"data\[4\]\.mach must be bigger than 0"),
        (lambda data: data[5].update(extra=1), r"data\[5\] must not contain \{'extra'\}"),
        (lambda data: data[1].update(sha256="x"), r"data\[1\]\.sha256 must match pattern"),
    ],
)
def test_a_damaged_cases_file_names_itself_the_record_and_the_fault(
    finished_run, tmp_path, damage, where
):
    """A record without CL, a Mach given as text, a boolean for a number, a Mach of 0 (the
    schema's exclusive minimum), an unknown field, a malformed digest: each stops reading with
    the file, the record's index and field, and what to do."""
    data = json.loads((finished_run / "build" / "cases.json").read_text())
    damage(data)
    path = tmp_path / "cases.json"
    path.write_text(json.dumps(data))
    with pytest.raises(TvcaeroError, match=where) as caught:
        read_records(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: the case records do not match data/cases.schema.json")
    assert message.endswith("delete the file and run the workflow again")


def test_a_truncated_cases_file_is_reported_not_raised_as_json_error(finished_run, tmp_path):
    path = tmp_path / "cases.json"
    path.write_text((finished_run / "build" / "cases.json").read_text()[:100])
    with pytest.raises(TvcaeroError, match=rf"^{path}: cannot read the case records"):
        read_records(path)
