"""File helpers: atomic writes with the usual permissions, and the publish command."""

import hashlib
import json
import os
import stat

import pytest

from tvcaero import files
from tvcaero.pipeline import publish


def test_write_atomic_writes_the_bytes_with_the_mode_of_a_new_file(tmp_path):
    mask = os.umask(0o027)
    files._umask.cache_clear()
    try:
        target = tmp_path / "sub" / "out.json"
        files.write_atomic(target, "α = 2.5°\n")
        mode = stat.S_IMODE(target.stat().st_mode)
    finally:
        os.umask(mask)
        files._umask.cache_clear()
    assert target.read_bytes() == "α = 2.5°\n".encode()
    assert mode == 0o640  # 0666 less the umask 027, not mkstemp's private 0600


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "fits.json"
    target.write_text("last good\n")

    def fail(*args):
        raise OSError("disk full")

    monkeypatch.setattr(files.os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        files.write_atomic(target, "new\n")
    assert target.read_text() == "last good\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fits.json"]


def test_publish_puts_each_source_under_the_name_in_the_same_position(tmp_path):
    sources = [tmp_path / "a.txt", tmp_path / "b.txt"]
    for source in sources:
        source.write_text(source.name)
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "stale.txt").write_text("old set")
    log, manifest = tmp_path / "publish.log", tmp_path / "build" / "publish.json"
    publish.main(
        [str(log), str(tmp_path / "out"), str(manifest), *map(str, sources), "x.txt", "sub/y.txt"]
    )
    out = tmp_path / "out"
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()) == [
        "sub/y.txt",
        "x.txt",
    ]
    assert [(out / "x.txt").read_text(), (out / "sub/y.txt").read_text()] == ["a.txt", "b.txt"]
    recorded = json.loads(manifest.read_text())["files"]
    assert recorded["x.txt"]["sha256"] == hashlib.sha256(b"a.txt").hexdigest()
    assert publish.fits_change(manifest) == ""
    (out / "x.txt").write_text("edited")
    assert publish.fits_change(manifest) != ""
    with pytest.raises(SystemExit, match=r"SOURCE\.\.\. NAME\.\.\."):
        publish.main([str(log), str(out), str(manifest), str(sources[0])])
