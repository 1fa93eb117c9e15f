"""PDF fonts embedded without their OpenType layout tables: a speed device of the figures.

The figures' PDFs embed their fonts as TrueType (Type 42, ``pdf.fonttype: 42`` in
``tvcaero.mplstyle``). matplotlib (``backend_pdf``, through its ``_backend_pdf_ps``) subsets
each font with fontTools and keeps the layout tables (GSUB, GPOS, GDEF, kern, MATH...); reading
and subsetting them is most of the cost: a subset of DejaVu Sans took 0.062 s with them and
0.022 s without (least of 8, fontTools 4.69), and a figure embeds four subsets (regular and
mathtext's oblique, twice); the figures in one process 1.94 s with, 1.51 s without
(``python -m bench.bench_figures``).

Premise: nothing reads those tables from a font embedded in a PDF. The text in a PDF is laid
out by its producer, which places every glyph itself (matplotlib shapes it with the font file
on disk, through libraqm, before it writes the page); a viewer draws the glyphs the page names
at the places it gives, from the outlines (glyf, loca), metrics (hmtx, hhea) and hinting
programs (fpgm, prep, cvt) of the font program, the tables the PDF format requires of it
(Adobe, *PDF Reference*, 6th ed. (PDF 1.7), 2006, §5.8 "Embedded Font Programs", p. 466;
ISO 32000-1:2008, §9.9). So with these tables dropped the page, its glyphs and their places
are the same; only the embedded font programs are smaller. The PNGs do not embed fonts and
are not affected. ``tests/test_pdffonts.py`` checks this on a saved figure, and fails when
matplotlib no longer builds its subsetting options with ``fontTools.subset.Options`` (then the
tables stay in).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from fontTools import subset

#: The tables of text layout: the OpenType advanced typographic tables (OpenType 1.9.1,
#: "Advanced Typographic Tables": BASE, GDEF, GPOS, GSUB, JSTF, MATH) and TrueType's kern.
LAYOUT_TABLES = ("BASE", "GDEF", "GPOS", "GSUB", "JSTF", "MATH", "kern")


class _WithoutLayout(subset.Options):
    """fontTools' subsetting options with the layout tables added to those dropped."""

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.drop_tables = [*self.drop_tables, *LAYOUT_TABLES]


@contextmanager
def layout_tables_dropped() -> Iterator[None]:
    """Inside the block, fonts that matplotlib embeds in a PDF leave out :data:`LAYOUT_TABLES`:
    ``fontTools.subset.Options``, with which matplotlib builds its subsetting options, is
    :class:`_WithoutLayout` there (and only there: restored on leaving, also on an error)."""
    original = subset.Options
    subset.Options = _WithoutLayout
    try:
        yield
    finally:
        subset.Options = original
