"""tvcaero.workarounds.pdffonts: the PDFs' embedded fonts lose their layout tables and nothing else
changes.

Each test saves the same figure (text, mathtext, the project's style) with and without the
device and reads the PDFs back: the font programs (FontFile2 streams), the glyph map of each
font (CIDToGIDMap) and the page. If matplotlib stops building its subsetting options with
``fontTools.subset.Options``, the layout tables come back and the first test fails.
"""

from __future__ import annotations

import contextlib
import io
import re
import zlib

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import pytest
from fontTools import subset
from fontTools.ttLib import TTFont

from tvcaero.products import figures
from tvcaero.workarounds.pdffonts import LAYOUT_TABLES, layout_tables_dropped

_OBJECT = re.compile(rb"(\d+) 0 obj\n(.*?)endobj", re.DOTALL)


def _saved(fmt: str, device: bool) -> bytes:
    """The bytes of one figure with plain text and mathtext (regular and oblique glyphs)."""
    with plt.style.context(figures.STYLE):
        figure, axes = plt.subplots()
        axes.plot([0.2, 0.7], [0.1, 0.5], label=r"$C_L$ at $\alpha$ = 2.5°")
        axes.set_xlabel(r"Freestream Mach number $M_\infty$")
        axes.set_title("Lift coefficient: AV Ta fi (kerning and ligature pairs)")
        axes.legend()
        buffer = io.BytesIO()
        metadata = {"Creator": None, "Producer": None, "CreationDate": None}
        with layout_tables_dropped() if device else contextlib.nullcontext():
            figure.savefig(buffer, format=fmt, metadata=metadata if fmt == "pdf" else None)
        plt.close(figure)
    return buffer.getvalue()


def _objects(pdf: bytes) -> dict[int, tuple[bytes, bytes | None]]:
    """Object number → (dictionary text, decompressed stream or None) of a matplotlib PDF."""
    found = {}
    for number, body in _OBJECT.findall(pdf):
        head, marker, rest = body.partition(b"stream\n")
        stream = None
        if marker:
            data = rest[: rest.rindex(b"endstream")].rstrip(b"\n")
            stream = zlib.decompress(data) if b"/FlateDecode" in head else data
        found[int(number)] = (head, stream)
    return found


def _fonts(pdf: bytes) -> list[tuple[TTFont, dict[int, str], bytes]]:
    """Each embedded TrueType font: the font program, its CID → glyph name map and its widths
    array (/W), in the order the PDF lists them."""
    objects = _objects(pdf)
    fonts = []
    for head, _ in objects.values():
        if b"/CIDFontType2" not in head:
            continue
        descriptor = objects[int(re.search(rb"/FontDescriptor (\d+) 0 R", head)[1])][0]
        program = objects[int(re.search(rb"/FontFile2 (\d+) 0 R", descriptor)[1])][1]
        cid_to_gid = objects[int(re.search(rb"/CIDToGIDMap (\d+) 0 R", head)[1])][1]
        widths = objects[int(re.search(rb"/W (\d+) 0 R", head)[1])][0]
        font = TTFont(io.BytesIO(program))
        order = font.getGlyphOrder()
        gids = [int.from_bytes(cid_to_gid[i : i + 2], "big") for i in range(0, len(cid_to_gid), 2)]
        names = {cid: order[gid] for cid, gid in enumerate(gids) if gid}
        fonts.append((font, names, widths))
    return fonts


def _page(pdf: bytes) -> bytes:
    """The page's content stream: every glyph drawn, and where."""
    objects = _objects(pdf)
    (page,) = [head for head, _ in objects.values() if re.search(rb"/Type /Page\b", head)]
    return objects[int(re.search(rb"/Contents (\d+) 0 R", page)[1])][1]


@pytest.fixture(scope="module")
def pdfs() -> dict[bool, bytes]:
    return {device: _saved("pdf", device) for device in (False, True)}


def test_the_embedded_fonts_lose_exactly_the_layout_tables(pdfs):
    before, after = _fonts(pdfs[False]), _fonts(pdfs[True])
    assert len(before) == len(after) >= 2  # regular text and mathtext's oblique
    assert any("GPOS" in font for font, _, _ in before)  # matplotlib keeps them by itself
    for (old, _, _), (new, _, _) in zip(before, after, strict=True):
        assert not set(LAYOUT_TABLES) & set(new.keys())
        assert set(new.keys()) == set(old.keys()) - set(LAYOUT_TABLES)


def test_the_page_and_every_glyph_and_width_are_the_same(pdfs):
    assert _page(pdfs[True]) == _page(pdfs[False])
    for (old, old_names, old_widths), (new, new_names, new_widths) in zip(
        _fonts(pdfs[False]), _fonts(pdfs[True]), strict=True
    ):
        assert new_names == old_names and new_widths == old_widths
        for name in new_names.values():
            old_glyph, new_glyph = old["glyf"][name], new["glyf"][name]
            assert new_glyph.getCoordinates(new["glyf"]) == old_glyph.getCoordinates(old["glyf"])
            assert new["hmtx"][name] == old["hmtx"][name]


def test_the_pdf_stays_deterministic_and_the_png_is_untouched(pdfs):
    assert _saved("pdf", True) == pdfs[True]
    assert _saved("png", True) == _saved("png", False)


def test_fonttools_options_are_restored_even_after_an_error():
    original = subset.Options
    with pytest.raises(RuntimeError), layout_tables_dropped():
        assert subset.Options is not original
        raise RuntimeError
    assert subset.Options is original
    assert "GPOS" not in subset.Options().drop_tables
