"""The ``tvcaero`` command line (tvcaero.cli.main): ``eval`` prints AeroModel's numbers, errors
go to stderr with exit status 2, ``example`` writes the bundled Fluent exports."""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys

import pytest

from conftest import ROOT
from tvcaero.cli import main
from tvcaero.model.evaluator import AeroModel

PATH = str(ROOT / "fits" / "coefficients.json")
STATE = ["--alpha", "3", "--velocity", "180", "--altitude", "1500"]
#: The table rows of the four loads, as the table labels them.
LOAD_LABELS = {
    "lift": "lift",
    "drag": "drag",
    "pitching_moment": "pitching moment (restoring +)",
    "rolling_moment": "rolling moment",
}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def table(text: str) -> dict[str, float]:
    """label → value of the lines `  <label> <value> <unit>` of the printed table."""
    rows = {}
    for line in text.splitlines()[1:]:
        label, value, _unit = line.strip().rsplit(maxsplit=2)
        rows[label] = float(value)
    return rows


def test_eval_table_prints_the_model_loads(capsys):
    """The table's lift, drag and moments equal AeroModel.loads (6 significant digits)."""
    code, out, err = run(capsys, "eval", "--coefficients", PATH, *STATE)
    assert code == 0 and err == ""
    assert out.startswith("alpha = 3 deg, V = 180 m/s, altitude = 1500 m")
    loads = AeroModel.from_json(PATH).loads(3.0, 180.0, 1500.0)
    rows = table(out)
    for key, label in LOAD_LABELS.items():
        assert rows[label] == pytest.approx(loads[key], rel=1e-5, abs=1e-12), key
    assert rows["Mach number"] == pytest.approx(loads["mach"], rel=1e-5)


def test_eval_json_has_the_same_numbers(capsys):
    """--json prints one object whose loads and coefficients are AeroModel's, exactly."""
    code, out, _ = run(capsys, "eval", "--coefficients", PATH, *STATE, "--json")
    assert code == 0
    values = json.loads(out)["values"]
    model = AeroModel.from_json(PATH)
    loads = model.loads(3.0, 180.0, 1500.0)
    coefficients = model.coefficients(3.0, loads["mach"], velocity=180.0)
    for key, value in (coefficients | loads).items():
        assert values[key] == pytest.approx(value, rel=1e-15, abs=1e-300), key


def test_eval_passes_rates_and_cg(capsys):
    """--pitch-rate, --roll-rate and --x-cg reach the model."""
    argv = ["--pitch-rate", "0.4", "--roll-rate", "-2.5", "--x-cg", "1.6", "--json"]
    code, out, _ = run(capsys, "eval", "--coefficients", PATH, *STATE, *argv)
    assert code == 0
    values = json.loads(out)["values"]
    model = AeroModel.from_json(PATH)
    loads = model.loads(3.0, 180.0, 1500.0, pitch_rate=0.4, roll_rate=-2.5, x_cg=1.6)
    coefficients = model.coefficients(3.0, loads["mach"], 0.4, -2.5, 180.0, 1.6)
    for key, value in (coefficients | loads).items():
        assert values[key] == pytest.approx(value, rel=1e-15), key
    assert values["CM_q"] > 0 and values["Cl_p"] > 0  # q > 0 restores; p < 0 is opposed
    default = json.loads(run(capsys, "eval", "--coefficients", PATH, *STATE, "--json")[1])["values"]
    assert values["pitching_moment"] != default["pitching_moment"]
    assert values["rolling_moment"] != 0.0 == default["rolling_moment"]


#: The unit of every input and result, written out here from AeroModel's docstrings.
UNITS = {
    "alpha_deg": "deg",
    "velocity": "m/s",
    "altitude": "m",
    "pitch_rate": "rad/s",
    "roll_rate": "rad/s",
    "x_cg": "m",
    **dict.fromkeys(("mach", "CL", "CD", "CM", "CL_q", "CM_q", "Cl_p"), "1"),
    **dict.fromkeys(("CL_total", "CD_total", "CM_total", "Cl_total"), "1"),
    "density": "kg/m^3",
    "dynamic_pressure": "Pa",
    "lift": "N",
    "drag": "N",
    "pitching_moment": "N*m",
    "rolling_moment": "N*m",
}


def test_eval_json_has_inputs_and_units(capsys):
    """--json holds the file, the inputs as given (x_cg: the fitted CG when not given), the
    values and the unit of every input and value."""
    argv = ["--alpha", "-2.5", "--velocity", "150", "--altitude", "800", "--roll-rate", "1.5"]
    code, out, _ = run(capsys, "eval", "--coefficients", PATH, *argv, "--json")
    assert code == 0
    document = json.loads(out)
    assert sorted(document) == ["coefficients", "inputs", "units", "values"]
    assert document["coefficients"] == PATH
    assert document["inputs"] == {
        "alpha_deg": -2.5,
        "velocity": 150.0,
        "altitude": 800.0,
        "pitch_rate": 0.0,
        "roll_rate": 1.5,
        "x_cg": 60 * 0.0254,  # config.yaml: cg_from_nose 60 in
    }
    assert document["units"] == UNITS
    assert set(document["values"]) == set(UNITS) - set(document["inputs"])


@pytest.mark.parametrize("option", ["--alpha", "--velocity", "--altitude", "--x-cg"])
@pytest.mark.parametrize("text", ["nan", "inf", "-inf"])
def test_non_finite_option_is_our_message(capsys, option, text):
    """--alpha nan (or inf) is refused by the argument parser, naming the option: exit 2,
    a usage line and one error line, no traceback, nothing on stdout."""
    state = dict(zip(STATE[::2], STATE[1::2], strict=True)) | {option: text}
    argv = [f"{name}={value}" for name, value in state.items()]  # = keeps -inf a value
    with pytest.raises(SystemExit) as raised:
        main(["eval", "--coefficients", PATH, *argv])
    out, err = capsys.readouterr()
    assert raised.value.code == 2 and out == ""
    assert err.splitlines()[-1] == (
        f"tvcaero eval: error: argument {option}: {text!r} is not a finite number"
    )


def test_non_finite_result_is_refused_not_printed(capsys, monkeypatch):
    """If the model ever returned NaN at a valid state (a bug), --json prints nothing and
    the error names the value, instead of printing the non-JSON literal NaN."""
    loads = AeroModel.loads

    def broken(self, *args, **kwargs):
        return loads(self, *args, **kwargs) | {"lift": math.nan}

    monkeypatch.setattr(AeroModel, "loads", broken)
    code, out, err = run(capsys, "eval", "--coefficients", PATH, *STATE, "--json")
    assert code == 2 and out == ""
    assert err.startswith("tvcaero: error:") and "lift" in err and "bug" in err


def _command(*argv: str) -> list[str]:
    return [sys.executable, "-m", "tvcaero.cli", "eval", "--coefficients", PATH, *STATE, *argv]


@pytest.mark.parametrize("argv", [["--json"], []], ids=["json", "table"])
def test_closed_pipe_exits_quietly(argv):
    """stdout is a pipe whose reader has gone before anything is written (the parent closes
    it at once; the interpreter takes far longer to start): exit 1, as Python's docs of
    SIGPIPE recommend, and nothing on stderr (no BrokenPipeError traceback, no 'Exception
    ignored')."""
    process = subprocess.Popen(_command(*argv), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    process.stdout.close()
    err = process.stderr.read()
    process.stderr.close()
    assert process.wait() == 1
    assert err == b""


def test_piped_into_head_has_no_traceback():
    """`tvcaero eval ... --json | head -1`: the first line of the object, a clean stderr."""
    command = " ".join(_command("--json")) + " | head -1"
    result = subprocess.run(
        ["sh", "-c", command], capture_output=True, text=True, check=False, env=os.environ
    )
    assert result.stdout == "{\n"
    assert "Traceback" not in result.stderr and "Error" not in result.stderr


def test_supersonic_is_an_error(capsys):
    """400 m/s at 1500 m is Mach 1.2: 'tvcaero: error:' on stderr, status 2, nothing on stdout."""
    argv = ["--alpha", "3", "--velocity", "400", "--altitude", "1500"]
    code, out, err = run(capsys, "eval", "--coefficients", PATH, *argv)
    assert code == 2
    assert out == ""
    assert err.startswith("tvcaero: error:") and "Mach" in err


def test_missing_file_is_an_error(capsys, tmp_path):
    """A missing coefficients file: status 2 and its path in the message."""
    missing = str(tmp_path / "nowhere" / "coefficients.json")
    code, _, err = run(capsys, "eval", "--coefficients", missing, *STATE)
    assert code == 2
    assert err.startswith("tvcaero: error:") and missing in err


def test_extrapolation_warning_goes_to_stderr(capsys):
    """α = 8° is outside the fit: one warning line on stderr, the result still on stdout."""
    argv = ["--alpha", "8", "--velocity", "180", "--altitude", "1500", "--json"]
    code, out, err = run(capsys, "eval", "--coefficients", PATH, *argv)
    assert code == 0
    assert json.loads(out)["values"]["CL"] > 0
    lines = err.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("tvcaero: warning:") and "alpha" in lines[0]


def test_example_writes_eighteen_cases_and_manifest(capsys, tmp_path):
    """`example DIR` writes the 18 case files and cases.csv into DIR and prints every path it
    wrote (other forms, such as report files, may go into subfolders)."""
    code, out, _ = run(capsys, "example", str(tmp_path))
    assert code == 0
    files = sorted(p.name for p in tmp_path.iterdir() if p.is_file())
    assert len(files) == 19 and "cases.csv" in files
    cases = [name for name in files if name != "cases.csv"]
    assert len(cases) == 18 and all(name.endswith(".frp") for name in cases)
    printed = out.split()
    assert {str(tmp_path / name) for name in files} <= set(printed)
    assert all((tmp_path / path).is_file() for path in printed)
    with (tmp_path / "cases.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert sorted(r["file"] for r in rows) == cases
    assert {float(r["alpha_deg"]) for r in rows} == {0.0, 2.5, 5.0}
    assert {float(r["mach"]) for r in rows} == {0.2, 0.3, 0.4, 0.5, 0.6, 0.7}


def test_example_grid_options(capsys, tmp_path):
    """--alphas/--machs choose the grid: 2 × 1 case files plus cases.csv."""
    code, _, _ = run(capsys, "example", str(tmp_path), "--alphas", "0", "4", "--machs", "0.3")
    assert code == 0
    files = sorted(p.name for p in tmp_path.iterdir() if p.is_file())
    assert files == ["alpha0_mach0.3.frp", "alpha4_mach0.3.frp", "cases.csv"]
