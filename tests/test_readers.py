"""The case-reader interface (`tvcaero.cases.readers`): each file's reader is chosen by its content,
a file no reader recognises is refused naming the readers tried, and every reader's files end
in one record (`CaseLoads`) that the typed settings, rebuilt from their plain params, reduce."""

from __future__ import annotations

import copy
import shutil
from pathlib import Path

import pytest
import yaml

from conftest import ROOT
from tvcaero.cases.readers import fluent_reports, fluent_tables
from tvcaero.cases.readers.dispatch import READERS, read_case, reader_of
from tvcaero.cases.readers.fluent_reports import read_report_file
from tvcaero.cases.readers.fluent_tables import read_blocks
from tvcaero.cases.readers.text import decode
from tvcaero.errors import ReductionError
from tvcaero.settings.config import ReductionSettings, load_settings
from tvcaero.settings.params import from_plain, to_plain

DATA = Path(__file__).parent / "data" / "fluent-samples"
COPY = DATA / "frp-fluent15-wgryglas-CoPy.txt"  # a centre-of-pressure table: no force table
FX = DATA / "frp-fluent15-wgryglas-FX.txt"
LIFT_RFILE = DATA / "report-file-fluent2022R2-adipatel28-airfoil-lift-rfile.out"
SHIPPED = yaml.safe_load((ROOT / "config.yaml").read_text())
REPORT_FILES = yaml.safe_load((ROOT / "cfd_exports/report_files/config.yaml").read_text())


def _report_file_settings():
    config = copy.deepcopy(SHIPPED)
    for key, value in REPORT_FILES.items():
        if isinstance(value, dict) and isinstance(config.get(key), dict):
            config[key].update(value)
        else:
            config[key] = value
    return load_settings(config)


def test_each_genuine_sample_is_recognised_by_its_own_reader_only():
    """A Fluent force-table export is recognised by the table reader alone, a report file by
    the report-file reader alone."""
    for path, reader in ((FX, fluent_tables), (LIFT_RFILE, fluent_reports)):
        text = decode(path.read_bytes(), str(path))
        assert [r for r in READERS if r.recognises(text)] == [reader], path.name


def test_a_file_no_reader_recognises_names_the_file_and_the_readers_tried(tmp_path):
    """The genuine centre-of-pressure export listed as a case's file: refused, naming it and
    both readers (before: reduced as an export with no tables, 'no force table found')."""
    path = tmp_path / COPY.name
    shutil.copy2(COPY, path)
    settings = load_settings(copy.deepcopy(SHIPPED)).reduction
    with pytest.raises(ReductionError) as caught:
        read_case([str(path)], settings, "c")
    message = str(caught.value)
    assert message.startswith(f"{path}: no reader recognises this file")
    assert "Fluent force tables: no force table" in message
    assert "Fluent report files: no quoted title line" in message


def test_report_file_pattern_picks_the_reader_before_the_content(tmp_path):
    """A file named as a report file is read as one whatever it holds; a report file named
    otherwise is refused naming the pattern."""
    settings = _report_file_settings().reduction
    text = FX.read_text()
    assert reader_of("x/drag-rfile.out", text, settings) is fluent_reports
    with pytest.raises(ReductionError, match=r"does not match exports\.report_files\.pattern"):
        reader_of("x/lift.txt", LIFT_RFILE.read_text(), settings)


def test_the_record_of_a_table_export_is_its_tables_net_totals():
    """The record of the genuine FX export: the Net totals of its tables (the last of each
    kind), with their lines, and no histories."""
    settings = load_settings(copy.deepcopy(SHIPPED)).reduction
    loads = read_case([str(FX)], settings, "fx")
    blocks = read_blocks(FX)
    assert [(load.total, load.line) for load in loads.loads] == [(b.total, b.line) for b in blocks]
    assert loads.half_domain is True and dict(loads.statistics) == {}


def test_the_record_of_a_report_file_case_is_its_window_means(tmp_path):
    """A bundled report-file case: one load per report definition, the mean of the last
    `window` rows of its column, named by the column list's line. The forces are in N (their
    rows read here from the text); cm-pitch is a coefficient: times Fluent's defaults
    ½·1.225 kg/m³·(1 m/s)²·1 m²·1 m = 0.6125 N·m."""
    settings = _report_file_settings().reduction
    folder = ROOT / "cfd_exports/report_files/alpha5_mach0.5"
    loads = read_case([str(p) for p in sorted(folder.iterdir())], settings, "c")
    window = settings.convergence.window
    by_file = {Path(load.path).name: load for load in loads.loads}
    for name in ("drag-rfile.out", "lift-rfile.out"):
        lines = (folder / name).read_text().splitlines()
        assert lines[0].startswith("# reconstructed CFD")  # the example's comment line, skipped
        assert lines[by_file[name].line - 1] == lines[3] and lines[3].startswith("(")
        rows = [float(line.split()[1]) for line in lines[4:]][-window:]
        assert by_file[name].total == pytest.approx((sum(rows) / window,), rel=1e-12)
    coefficients = read_report_file(folder / "moment-rfile.out").series("cm-pitch")[-window:]
    moment = by_file["moment-rfile.out"]
    assert moment.total == pytest.approx((0.6125 * coefficients.mean(),), rel=1e-12)
    assert (moment.kind, moment.direction, moment.center) == ("moment", (0.0, 1.0, 0.0), (0, 0, 0))
    assert sorted(loads.statistics) == sorted(settings.report_definitions)


@pytest.mark.parametrize("report_files", [False, True])
def test_reduction_settings_cross_the_params_boundary_unchanged(report_files):
    """What products.smk passes (`to_plain`) and its reduce rule rebuilds (`from_plain`) is the
    settings themselves, for the table and the report-file configs."""
    settings = (_report_file_settings() if report_files else load_settings(SHIPPED)).reduction
    plain = to_plain(settings)
    assert from_plain(ReductionSettings, plain) == settings
    assert yaml.safe_load(yaml.safe_dump(plain)) == plain  # plain data only
