"""Decode an export's bytes to text, refusing what cannot be a CFD export (every reader reads
its files through :func:`decode`, so the checks hold for every solver)."""

from __future__ import annotations

import re

from tvcaero.errors import FluentParseError

#: A number as the solvers print one (C's %g, as Fluent, OpenFOAM and SU2 write): no NaN, no
#: digit separators, ASCII digits only; the pattern (for larger patterns) and the whole-token
#: match.
NUMBER_TEXT = r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
NUMBER = re.compile(rf"^{NUMBER_TEXT}$")


def decode(data: bytes, path: str = "<bytes>") -> str:
    """Text of an export: UTF-16 if it has that byte-order mark (a PowerShell redirect), else
    UTF-8 with or without a BOM, else Latin-1 (Windows zone names; every byte decodes).

    Refuses, naming `path`, what cannot be a Fluent export: an empty or blank file, UTF-16
    without a byte-order mark, and binary data (a NUL byte; Fluent's text never has one).
    UTF-16 without a BOM is refused, not guessed: Fluent writes 8-bit text (every sample in
    shared/fluent-samples is ASCII), so such a file was re-saved by another tool, and its
    encoding is only a guess from where its NUL bytes fall.
    """
    if not data:
        raise FluentParseError(f"the file is empty (0 bytes); {_WRITE_AGAIN}", path)
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        try:
            text = data.decode("utf-16")
        except UnicodeDecodeError as e:
            raise FluentParseError(
                f"starts with a UTF-16 byte-order mark but byte {e.start} is not UTF-16 "
                f"({e.reason}): the file is binary or cut; {_WRITE_AGAIN}",
                path,
            ) from e
    elif b"\0" in data:
        raise FluentParseError(_nul_message(data), path)
    else:
        try:
            text = data.decode("utf-8-sig")
        except UnicodeDecodeError:
            text = data.decode("latin-1")
    if not text.strip(" \t\r\n\f\v\ufeff"):
        raise FluentParseError(
            f"the file holds only whitespace ({len(data)} bytes), no text; {_WRITE_AGAIN}", path
        )
    return text


_WRITE_AGAIN = (
    "write the export again from Fluent (Reports > Forces > Write, or the report file of the "
    "report definition), or correct its line in the manifest"
)


def _nul_message(data: bytes) -> str:
    """What a file with NUL bytes is: UTF-16 text without its byte-order mark (ASCII text in
    UTF-16 has a NUL in every second byte, and none in the others), or binary data."""
    for order, high, low in (("LE", data[1::2], data[0::2]), ("BE", data[0::2], data[1::2])):
        if 0 not in low and high.count(0) * 2 >= len(high):
            return (
                f"this is UTF-16{order} text without a byte-order mark (a NUL in every second "
                "byte), not the 8-bit text Fluent writes; re-save it as UTF-8, e.g. "
                f"`iconv -f UTF-16{order} -t UTF-8 old > new`, and list the new file"
            )
    return (
        f"the file is binary, not text: byte {data.index(0)} is NUL (a case or data file, an "
        f"archive, or a corrupted copy?); {_WRITE_AGAIN}"
    )
