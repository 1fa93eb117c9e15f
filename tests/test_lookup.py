"""fits/tables/: the lookup tables read back equal the evaluator at the grid points, and
bilinear interpolation between them stays within the tolerance each file states."""

from __future__ import annotations

import csv
import re
import warnings

import numpy as np
import pytest
import yaml

from conftest import ROOT
from tvcaero import AeroModel
from tvcaero.errors import ConfigError
from tvcaero.products.lookup import bilinear, write_tables
from tvcaero.products.names import GRID_FILES, LONG_FILE
from tvcaero.settings.config import GridAxis, TableGrid, grid_axis, load_settings

TABLES = ROOT / "fits" / "tables"
COEFFICIENTS = ROOT / "fits" / "coefficients.json"
MODEL = AeroModel.from_json(COEFFICIENTS)


def _read_grid(path):
    lines = path.read_text().splitlines()
    comments = [line for line in lines if line.startswith("#")]
    rows = list(csv.reader(line for line in lines if not line.startswith("#")))
    alpha = np.array([float(x) for x in rows[0][1:]])
    mach = np.array([float(r[0]) for r in rows[1:]])
    table = np.array([[float(x) for x in r[1:]] for r in rows[1:]])
    return comments, mach, alpha, table


@pytest.mark.parametrize("name", sorted(GRID_FILES))
def test_grid_table_equals_the_model_at_its_points(name):
    comments, mach, alpha, table = _read_grid(TABLES / GRID_FILES[name])
    np.testing.assert_allclose(alpha, np.arange(-5, 5.25, 0.5))  # config.yaml's tables grid
    np.testing.assert_allclose(mach, np.arange(0.2, 0.7001, 0.05))
    m, a = np.meshgrid(mach, alpha, indexing="ij")
    np.testing.assert_allclose(table, MODEL.coefficients(a, m)[name], rtol=1e-15, atol=0)
    assert any("extrapolation policy" in c for c in comments)
    assert any("S_ref = " in c and "d = " in c for c in comments)


#: Rounding of one bilinear interpolation against one evaluation of the model, in units of
#: max|table|·eps: the weights (1 − u)(1 − v) … carry at most 3 roundings each, the four
#: products and three sums 7 more, all on values at most max|table| with weights summing to 1
#: (about 10 eps), and the model's own evaluation of the formula a few roundings (the paper's
#: Eqs 3, 4, 6: at most 6 operations); 16 covers both. C_D (Eq 4, A·|α| + B) is linear in each
#: cell, so its interpolation error is this rounding alone (8.3e-17 seen with NumPy 2.5).
ROUNDING_EPS = 16


def _second_derivative_bounds(name: str, mach, alpha) -> tuple[float, float]:
    """max |∂²f/∂M²| and max |∂²f/∂α²| over the table's cells, by central second differences
    on a grid 20 times finer than the table's (α > 0 only: the models are odd or even in α,
    and C_D's |α| kink at α = 0 lies on a grid line, so no cell spans it)."""
    m = np.linspace(mach[0], mach[-1], 20 * (len(mach) - 1) + 1)
    a = np.linspace(0.0, alpha[-1], 20 * (len(alpha) - 1) // 2 + 1)[1:]
    hm, ha = m[1] - m[0], a[1] - a[0]
    mm, aa = np.meshgrid(m, a, indexing="ij")
    f = MODEL.coefficients(aa, mm)[name]
    f_mm = (f[2:, :] - 2 * f[1:-1, :] + f[:-2, :]) / hm**2
    f_aa = (f[:, 2:] - 2 * f[:, 1:-1] + f[:, :-2]) / ha**2
    return float(np.abs(f_mm).max()), float(np.abs(f_aa).max())


@pytest.mark.parametrize("name", sorted(GRID_FILES))
def test_bilinear_interpolation_stays_within_the_stated_tolerance(name):
    """At 4000 random points the interpolation error is within the bound of tensor-product
    linear interpolation, h_M²/8·max|f_MM| + h_α²/8·max|f_αα| (f − I_M I_α f = (f − I_M f)
    + I_M(f − I_α f), each part bounded by the one-dimensional h²/8·max|f''|), plus rounding
    (:data:`ROUNDING_EPS`); the headers' stated error (the worst on a 4×4 sub-grid per cell) is
    honest to 5 % of itself plus that rounding; both are small against coefficients of
    order 0.1–0.7."""
    comments, mach, alpha, table = _read_grid(TABLES / GRID_FILES[name])
    stated = float(re.search(r"stays within (\S+) \(absolute\)", "\n".join(comments)).group(1))
    rng = np.random.default_rng(7)
    at_mach, at_alpha = rng.uniform(0.2, 0.7, 4000), rng.uniform(-5, 5, 4000)
    error = np.abs(
        bilinear(mach, alpha, table, at_mach, at_alpha)
        - MODEL.coefficients(at_alpha, at_mach)[name]
    )
    f_mm, f_aa = _second_derivative_bounds(name, mach, alpha)
    # 1.01: the second differences sample the derivatives' maxima on a grid, not exactly
    truncation = 1.01 * (np.diff(mach).max() ** 2 * f_mm + np.diff(alpha).max() ** 2 * f_aa) / 8
    rounding = ROUNDING_EPS * np.finfo(float).eps * np.abs(table).max()
    assert error.max() <= truncation + rounding
    assert error.max() <= 1.05 * stated + rounding  # 4000 points may find a worse one than 16
    assert stated < 2e-3


def test_symmetry_in_the_tables():
    """CL and CM odd, CD even in α (the α = 0 column is the middle one)."""
    for name, sign in (("CL", -1), ("CD", 1), ("CM", -1)):
        *_, table = _read_grid(TABLES / GRID_FILES[name])
        np.testing.assert_allclose(table[:, ::-1], sign * table, rtol=1e-12, atol=1e-15)


def test_long_table_rows_and_rate_derivatives():
    lines = (TABLES / LONG_FILE).read_text().splitlines()
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    assert len(rows) == 11 * 21
    for row in rows[::37]:
        mach, alpha = float(row["mach"]), float(row["alpha_deg"])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            static = MODEL.coefficients(alpha, mach)
            rates = MODEL.rate_derivatives(mach)
        for key in ("CL", "CD", "CM"):
            assert float(row[key]) == static[key]
        for key in ("CL_qhat", "CM_qhat", "Cl_phat"):
            assert float(row[key]) == rates[key]
        assert row["extrapolated"] == "0"  # the shipped grid lies inside the fitted range


def test_extrapolated_is_set_exactly_outside_the_fitted_range(tmp_path):
    """A grid wider than the fitted range (|α| <= 5°, 0.2 <= Mach <= 0.7 in fits/): the flag
    is 1 exactly at the cells with |α| > 5 or Mach < 0.2 or Mach > 0.7, and each value is the
    evaluator's."""
    grid = TableGrid(alpha_deg=GridAxis(-7.5, 7.5, 2.5), mach=GridAxis(0.1, 0.8, 0.1))
    write_tables(MODEL, grid, tmp_path)
    lines = (tmp_path / LONG_FILE).read_text().splitlines()
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    assert len(rows) == 8 * 7
    for row in rows:
        mach, alpha = float(row["mach"]), float(row["alpha_deg"])
        outside = abs(alpha) > 5 or mach < 0.2 or mach > 0.7
        assert row["extrapolated"] == ("1" if outside else "0"), (mach, alpha)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            assert float(row["CL"]) == MODEL.coefficients(alpha, mach)["CL"]
    assert sum(row["extrapolated"] == "1" for row in rows) == 8 * 7 - 6 * 5


def test_rate_derivatives_are_the_small_rate_slopes():
    """∂C/∂q̂ from the evaluator's own rate terms at a small rate: q̂ = q d/(2V)."""
    v, d, q = 180.0, MODEL.reference_length, 1e-4
    terms = MODEL.coefficients(0.0, 0.5, pitch_rate=q, roll_rate=q, velocity=v)
    derivatives = MODEL.rate_derivatives(0.5)
    qhat = q * d / (2 * v)
    assert terms["CL_q"] / qhat == pytest.approx(derivatives["CL_qhat"], rel=1e-6)
    assert terms["CM_q"] / qhat == pytest.approx(derivatives["CM_qhat"], rel=1e-6)
    assert terms["Cl_p"] / qhat == pytest.approx(derivatives["Cl_phat"], rel=1e-12)
    assert derivatives["CM_qhat"] > 0 > derivatives["Cl_phat"]


def test_grid_axis_rejects_uneven_steps():
    np.testing.assert_allclose(grid_axis(0.2, 0.7, 0.05, "mach"), np.linspace(0.2, 0.7, 11))
    with pytest.raises(ValueError, match="whole number of steps"):
        grid_axis(0.2, 0.7, 0.3, "mach")


def _grid(mach_max: float) -> TableGrid:
    return TableGrid(alpha_deg=GridAxis(0, 5, 2.5), mach=GridAxis(0.5, mach_max, 0.05))


def test_tables_refuse_a_grid_above_max_mach(tmp_path):
    """A grid to Mach 0.95 (below 1, which the tables took before) for a file whose max_mach
    is 0.9: ConfigError naming tables.mach, the limit and the file, and no table written."""
    with pytest.raises(ConfigError) as raised:
        write_tables(AeroModel.from_json(COEFFICIENTS), _grid(0.95), tmp_path, str(COEFFICIENTS))
    message = str(raised.value)
    assert message.startswith("tables.mach:") and "model.max_mach = 0.9" in message
    assert str(COEFFICIENTS) in message
    assert list(tmp_path.iterdir()) == []


def test_tables_up_to_max_mach_are_written_and_say_the_limit(tmp_path):
    """A grid that ends at max_mach 0.9 is written; its header names the limit."""
    written = write_tables(AeroModel.from_json(COEFFICIENTS), _grid(0.9), tmp_path)
    comments, mach, _, table = _read_grid(tmp_path / GRID_FILES["CM"])
    assert mach[-1] == 0.9 and np.isfinite(table).all() and len(written) == 4
    assert any("never use it above Mach 0.9 (model.max_mach" in line for line in comments)


def _config(tables_mach_max: float, **model) -> dict:
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    config["tables"]["mach"]["max"] = tables_mach_max
    config["model"] = model
    return config


def test_config_refuses_tables_above_max_mach():
    """config.yaml with tables.mach.max 0.95 and the default model.max_mach 0.9: the
    ConfigError is raised while the config is read, naming both keys."""
    with pytest.raises(ConfigError, match=r"tables\.mach.*model\.max_mach = 0\.9"):
        load_settings(_config(0.95))
    assert load_settings(_config(0.95, max_mach=0.95)).model.max_mach == 0.95


@pytest.mark.parametrize("limit", [1.0, 1.2, 0.0])
def test_config_max_mach_must_be_below_one(limit):
    """model.max_mach 1 or above (the models are subsonic), or 0: a schema error naming it."""
    with pytest.raises(ConfigError, match=r"model\.max_mach"):
        load_settings(_config(0.7, max_mach=limit))


def test_header_numbers_are_as_configured_or_rounded(tmp_path):
    """The # header gives the reference quantities in SI, rounded (0.5 ft^2 = 0.5 * 0.3048^2
    m^2 exactly), never a float's long repr such as 0.046451519999999996 (issue 10)."""
    grid = TableGrid(alpha_deg=GridAxis(0, 5, 2.5), mach=GridAxis(0.2, 0.7, 0.25))
    written = write_tables(AeroModel.from_json(ROOT / "fits" / "coefficients.json"), grid, tmp_path)
    for path in written:
        header = [line for line in path.read_text().splitlines() if line.startswith("#")]
        reference = next(line for line in header if line.startswith("# reference:"))
        assert reference == (
            "# reference: S_ref = 0.04645152 m^2, d = 0.1524 m, "
            "moment centre [1.524, 0, 0] m (export frame), "
            "1.524 m aft of the nose tip"
        ), path.name
        digits = [n.replace(".", "").lstrip("0") for n in re.findall(r"\d+\.\d+", " ".join(header))]
        assert max(map(len, digits)) <= 7, (path.name, digits)  # significant digits
