"""Workarounds of library behaviour, each module named by what it works around and each with a
premise test in ``tests/test_workarounds.py`` (or beside it) that fails when that behaviour
changes: Snakemake's exit timer (:mod:`.snakemake_timer`), the interpreter's final collection
(:mod:`.exitgc`) and matplotlib's PDF font embedding (:mod:`.pdffonts`)."""
