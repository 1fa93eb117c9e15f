"""config.yaml: the strict YAML reader, schema validation, unit conversion with pint, frame
and geometry checks, equal quantities giving equal settings (and no rerun)."""

from __future__ import annotations

import copy
import re
import shutil
from pathlib import Path

import pytest

from conftest import ROOT, changed, snakemake
from tvcaero.errors import ConfigError
from tvcaero.fit.document import reference_block
from tvcaero.settings.config import load_settings
from tvcaero.settings.configfile import read_config

SHIPPED_TEXT = (ROOT / "config.yaml").read_text()
SHIPPED = read_config(ROOT / "config.yaml")[0]
FT, INCH = 0.3048, 0.0254


def _config(**changes):
    return changed(SHIPPED, **changes)


def test_shipped_config_in_si():
    """The shipped values converted by hand: 0.5 ft² = 0.5·0.3048² m², 0.5 ft, 5 ft."""
    settings = load_settings(copy.deepcopy(SHIPPED))
    assert settings.reference.area == pytest.approx(0.5 * 0.3048**2, rel=1e-12)
    assert settings.reference.length == pytest.approx(0.1524, rel=1e-12)
    assert settings.reference.moment_center == pytest.approx((1.524, 0.0, 0.0), rel=1e-12)
    assert settings.freestream.pressure == 101325.0
    assert settings.freestream.temperature == 288.15
    assert settings.freestream.gas_constant == 287.05
    assert settings.half_domain is True
    assert list(settings.frame.pitch_axis) == [0.0, -1.0, 0.0]  # x × z = −y


def test_other_units_are_converted():
    settings = load_settings(
        _config(
            **{
                "reference.area": "72 in^2",
                "freestream.temperature": "15 degC",
                "freestream.pressure": "1 atm",
            }
        )
    )
    assert settings.reference.area == pytest.approx(72 * 0.0254**2, rel=1e-12)
    assert settings.freestream.temperature == pytest.approx(288.15)
    assert settings.freestream.pressure == pytest.approx(101325.0)


def test_freestream_defaults_are_sea_level():
    """Without a freestream section the schema's defaults (the paper's sea level) apply."""
    settings = load_settings(_config(freestream=None))
    assert (settings.freestream.pressure, settings.freestream.temperature) == (101325.0, 288.15)
    assert settings.freestream.gamma == 1.4


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"reference.areaa": "1 m^2"}, "'areaa' was unexpected"),
        ({"exports.half_domain": "yes"}, "exports.half_domain: 'yes' is not of type 'boolean'"),
        ({"reference.area": "0.5 ft"}, "reference.area: '0.5 ft' is not an area"),
        ({"reference.length": "6 parsecs per fortnight"}, "reference.length"),
        ({"reference.length": "-6 in"}, "must be positive"),
        ({"freestream.pressure": "101325"}, "freestream.pressure"),
        ({"freestream.pressure": 101325}, "is not of type 'string'"),
        ({"reference.moment_center": ["5 ft", "0 ft"]}, "moment_center"),
        ({"reference.moment_center": ["5 ft", "0 ft", "0 s"]}, "moment_center[2]"),
        ({"exports.frame.lift_at_zero_alpha": [0, 0, 2]}, "not a unit vector"),
        ({"exports.frame.lift_at_zero_alpha": [1, 0, 0]}, "must be orthogonal"),
        ({"reference": None}, "'reference' is a required property"),
    ],
)
def test_bad_config_is_a_clear_error(changes, message):
    with pytest.raises(ConfigError) as error:
        load_settings(_config(**changes))
    assert message in str(error.value)


def test_every_problem_is_listed_at_once():
    with pytest.raises(ConfigError) as error:
        load_settings(_config(**{"freestream.gama": 1.4, "reference.lenght": "1 m"}))
    assert "'gama' was unexpected" in str(error.value)
    assert "'lenght' was unexpected" in str(error.value)


# --- the strict reader (issue 10) -------------------------------------------------------------


def _line_of(text: str, fragment: str) -> int:
    """1-based line of the first line of `text` that contains `fragment`."""
    return next(i for i, line in enumerate(text.splitlines(), 1) if fragment in line)


def _read(tmp_path: Path, text: str):
    path = tmp_path / "config.yaml"
    path.write_text(text)
    return read_config(path)


def _refusal(tmp_path: Path, text: str) -> str:
    with pytest.raises(ConfigError) as error:
        load_settings(*_read(tmp_path, text))
    return str(error.value)


def test_duplicate_key_is_refused_with_both_lines(tmp_path):
    """A second `area:` under reference: today the last one wins silently."""
    text = SHIPPED_TEXT.replace("  area: 0.5 ft^2", "  area: 0.5 ft^2\n  area: 0.6 ft^2", 1)
    first = _line_of(text, "area: 0.5 ft^2")
    message = _refusal(tmp_path, text)
    assert f"config.yaml, line {first + 1}: the key 'area' appears twice" in message
    assert f"(first on line {first})" in message


def test_python_tag_is_refused_as_a_tag(tmp_path):
    """A Python tag is refused as a tag at its line (SafeLoader said 'tab indentation')."""
    text = SHIPPED_TEXT.replace(
        "  length: 0.5 ft ", "  length: !!python/object/apply:os.system ['true'] ", 1
    )
    line = _line_of(text, "!!python")
    message = _refusal(tmp_path, text)
    assert f"config.yaml, line {line}: the tag !!python/object/apply:os.system is not read" in (
        message
    )


def test_anchor_is_refused(tmp_path):
    text = SHIPPED_TEXT.replace("  length: 0.5 ft ", "  length: &d 0.5 ft ", 1)
    assert "anchors and aliases" in _refusal(tmp_path, text)


def test_use_yte_is_refused(tmp_path):
    text = "__use_yte__: true\n" + SHIPPED_TEXT
    message = _refusal(tmp_path, text)
    assert "config.yaml, line 1: __use_yte__ asks Snakemake to evaluate this file" in message


@pytest.mark.parametrize(
    ("value", "expected"),
    [("1e308", 1e308), ("1.5e0", 1.5), ("017", 17), ("0x1F", 31), ("0o17", 15), ("yes", "yes")],
)
def test_scalars_resolve_by_yaml_1_2(tmp_path, value, expected):
    """YAML 1.2 core schema: 1e308 is a float (YAML 1.1: a string), 017 is decimal (1.1: octal
    15), octal is written 0o17, yes is a string (1.1: true)."""
    config, _ = _read(tmp_path, f"value: {value}\n")
    assert config["value"] == expected
    assert type(config["value"]) is type(expected)


def test_huge_gamma_is_a_number_beyond_the_physical_bound(tmp_path):
    """gamma: 1e308 is read as the number 1e308 and refused by the schema's bound (a perfect
    gas has gamma <= 5/3), not as "'1e308' is not of type 'number'"."""
    text = SHIPPED_TEXT.replace("gamma: 1.4", "gamma: 1e308", 1)
    line = _line_of(text, "gamma: 1e308")
    message = _refusal(tmp_path, text)
    assert f"config.yaml, line {line}: freestream.gamma: 1e+308 is greater than the maximum" in (
        message
    )


@pytest.mark.parametrize("value", ["1e309", ".inf", "-.inf", ".nan"])
def test_non_finite_number_is_refused(tmp_path, value):
    text = SHIPPED_TEXT.replace("max_relative_drift: 0.005", f"max_relative_drift: {value}", 1)
    line = _line_of(text, "max_relative_drift:")
    message = _refusal(tmp_path, text)
    assert f"config.yaml, line {line}: convergence.max_relative_drift" in message
    assert "is not a finite number" in message


def test_schema_errors_name_the_line(tmp_path):
    text = SHIPPED_TEXT.replace("gamma: 1.4", "gama: 1.4", 1)
    assert f"config.yaml, line {_line_of(text, 'freestream:')}: freestream" in (
        _refusal(tmp_path, text)
    )


def test_overrides_merge_as_snakemake_merges_them(tmp_path):
    """--configfile files and --config values override config.yaml key by key (nested
    mappings merged) and are located as such."""
    extra = tmp_path / "extra.yaml"
    extra.write_text("reference:\n  length: 6 in\n")
    config, locator = read_config(ROOT / "config.yaml", [extra], {"reference": {"area": "1 m^2"}})
    assert config["reference"] == {
        "area": "1 m^2",
        "length": "6 in",
        "moment_center": ["5 ft", "0 ft", "0 ft"],
    }
    assert locator.at("reference.length").startswith(f"{extra}, line 2: ")
    assert locator.at("reference.area") == "--config: reference.area"
    assert locator.at("reference.moment_center[1]").startswith(f"{ROOT / 'config.yaml'}, line ")


# --- one source of truth for the CG (issue 10) ------------------------------------------------


def test_cg_from_nose_is_derived_from_the_nose_tip():
    """Shipped: nose at the origin, moment centre 5 ft aft along +x: x_CG = 60 in."""
    settings = load_settings(copy.deepcopy(SHIPPED))
    assert settings.geometry.cg_from_nose == pytest.approx(60 * INCH, rel=1e-12)
    assert settings.geometry.nose_tip == (0.0, 0.0, 0.0)
    moved = load_settings(_config(**{"geometry.nose_tip": ["-1 ft", "0 ft", "0 ft"]}))
    assert moved.geometry.cg_from_nose == pytest.approx(6 * FT, rel=1e-12)


def test_cg_along_a_tilted_body_axis():
    """Flow at α = 0 along (0.6, 0.8, 0): x_CG = (centre − nose)·e = (3, 4, 0) m · e = 5 m."""
    settings = load_settings(
        _config(
            **{
                "exports.frame.freestream_at_zero_alpha": [0.6, 0.8, 0],
                "reference.moment_center": ["3 m", "4 m", "0 m"],
            }
        )
    )
    assert settings.geometry.cg_from_nose == pytest.approx(5.0, rel=1e-12)


@pytest.mark.parametrize(
    ("center", "message"),
    [
        (["5 ft", "0 ft", "1 in"], "is 0.0254 m off the body axis"),
        (["-5 ft", "0 ft", "0 ft"], "is 1.524 m ahead of geometry.nose_tip"),
        (["0 ft", "0 ft", "0 ft"], "is 0 m ahead of geometry.nose_tip"),
    ],
)
def test_moment_centre_off_the_axis_or_ahead_of_the_nose_is_refused(center, message):
    with pytest.raises(ConfigError) as error:
        load_settings(_config(**{"reference.moment_center": center}))
    assert message in str(error.value)
    assert "reference.moment_center" in str(error.value)


@pytest.mark.parametrize(("cg", "nose"), [("60 in", "0 m"), ("30 in", "0.762 m")])
def test_old_cg_from_nose_says_which_nose_tip_to_write(cg, nose):
    """The issue's contradiction (cg_from_nose 30 in, centre at 5 ft) cannot be written: the
    message gives the nose tip 5 ft − 30 in = 0.762 m."""
    config = _config(**{"geometry.nose_tip": None})
    config["geometry"]["cg_from_nose"] = cg
    with pytest.raises(ConfigError) as error:
        load_settings(config)
    assert "geometry.cg_from_nose is replaced by geometry.nose_tip" in str(error.value)
    assert f"nose_tip: [{nose}, 0 m, 0 m] instead of cg_from_nose: {cg}" in str(error.value)


# --- equal quantities, equal settings; bounded values (issue 10) ------------------------------


def test_equal_quantities_give_identical_settings():
    """72 in² is 0.5 ft², 60 in is 5 ft: pint gives 5 ft as 1.5239999999999998 m; the
    settings (every param of every rule and the texts written to the products) are equal."""
    a = load_settings(copy.deepcopy(SHIPPED))
    b = load_settings(
        _config(
            **{
                "reference.area": "72 inch^2",
                "reference.moment_center": ["60 in", "0 m", "0 mm"],
                "geometry.span": "0.5 ft",
            }
        )
    )
    assert repr(a) == repr(b)
    block = reference_block(a.reference)
    assert block == reference_block(b.reference)
    texts = [block[key]["as_configured"] for key in ("area", "length", "moment_center")]
    assert texts == ["0.04645152 m^2", "0.1524 m", ["1.524 m", "0 m", "0 m"]]


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("reference.area", "1e-300 m^2", "outside the 1e-12 m^2 to 1e+12 m^2"),
        ("reference.length", "1e30 m", "outside the 1e-06 m to 1000000 m"),
        ("reference.length", "1e999 in", "'1e999 in' is not a finite length"),
        ("reference.area", "1e400 ft^2", "'1e400 ft^2' is not a finite area"),
    ],
)
def test_tiny_huge_or_infinite_reference_is_refused(key, value, message):
    with pytest.raises(ConfigError) as error:
        load_settings(_config(**{key: value}))
    assert message in str(error.value)
    assert key in str(error.value)


@pytest.mark.parametrize(
    ("alpha_step", "mach_step", "cells"),
    [(0.001, 0.001, "501 Mach x 10,001 alpha = 5,010,501 cells"), (1e-300, 0.05, "cells")],
)
def test_lookup_grid_over_a_million_cells_is_refused(alpha_step, mach_step, cells):
    """−5…5° in 0.001° steps is 10,001 points, Mach 0.2…0.7 in 0.001 is 501."""
    config = _config(
        **{
            "tables.alpha_deg": {"min": -5, "max": 5, "step": alpha_step},
            "tables.mach": {"min": 0.2, "max": 0.7, "step": mach_step},
        }
    )
    with pytest.raises(ConfigError) as error:
        load_settings(config)
    assert cells in str(error.value)
    assert "more than 1,000,000" in str(error.value)


# --- the same, through Snakemake ----------------------------------------------------------------


@pytest.fixture
def run_copy(finished_run, tmp_path) -> Path:
    directory = tmp_path / "w"
    shutil.copytree(finished_run, directory, symlinks=True)
    return directory


def _edit_config(directory: Path, old: str, new: str) -> None:
    config = directory / "config.yaml"
    assert old in config.read_text()
    config.write_text(config.read_text().replace(old, new, 1))


def test_yte_template_in_config_is_never_run(run_copy):
    """Snakemake's configfile loader ran ?__import__('os').system(...) of a config with
    __use_yte__: true; the config is data: the file is not created and the run stops."""
    directory = run_copy
    text = (
        (directory / "config.yaml")
        .read_text()
        .replace("  area: 0.5 ft^2", "  area: \"?__import__('os').system('touch PWNED')\"", 1)
    )
    (directory / "config.yaml").write_text("__use_yte__: true\n" + text)
    result = snakemake(directory, "--dry-run")
    assert not (directory / "PWNED").exists()
    assert result.returncode != 0
    output = result.stdout + result.stderr
    assert "config.yaml, line 1: __use_yte__ asks Snakemake" in output, output[-3000:]


def test_equal_area_in_other_units_runs_nothing_and_another_area_reruns(run_copy):
    """0.5 ft² -> 72 inch² leaves every param equal: nothing to do. 0.6 ft² reruns."""
    directory = run_copy
    _edit_config(directory, "area: 0.5 ft^2", "area: 72 inch^2")
    result = snakemake(directory, "--dry-run")
    assert result.returncode == 0, result.stderr[-3000:]
    assert "Nothing to be done" in result.stdout + result.stderr, result.stdout[-3000:]
    _edit_config(directory, "area: 72 inch^2", "area: 0.6 ft^2")
    result = snakemake(directory, "--dry-run")
    assert re.search(r"checkpoint reduce:", result.stdout), result.stdout[-3000:]


def test_config_override_on_the_command_line_is_read(run_copy):
    """--config reference=... overrides config.yaml's reference key by key (Snakemake's
    parser reads the mapping as strings); a bad value names --config."""
    directory = run_copy
    result = snakemake(directory, "--dry-run", "--config", "reference={area: 72 inch^2}")
    assert "Nothing to be done" in result.stdout + result.stderr, result.stderr[-3000:]
    result = snakemake(directory, "--dry-run", "--config", "reference={area: 1e-300 m^2}")
    assert result.returncode != 0
    assert "--config: reference.area: '1e-300 m^2'" in result.stdout + result.stderr
