"""Reading and writing numeric CSV tables with errors that name the file, row and column."""

from __future__ import annotations

import csv
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from .errors import InputDataError, PedalingError


def read_numeric_csv(path: str | Path, required=(), alternatives=()) -> dict[str, np.ndarray]:
    """The `required` columns of a CSV with a header row, plus the first complete set of
    `alternatives` (a list of column-name lists), every cell of them a finite number.

    Raises InputDataError for a missing or empty file, a missing column, or a cell that is
    text, empty or NaN (with its row, counting the header as row 1).
    """
    path = Path(path)
    if not path.is_file():
        raise InputDataError(f"{path}: file not found")
    try:
        with path.open(newline="", encoding="utf-8-sig") as stream:
            rows = list(csv.reader(stream))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputDataError(f"{path}: cannot read as CSV: {exc}") from None
    rows = [r for r in rows if any(cell.strip() for cell in r)]
    if not rows:
        raise InputDataError(f"{path}: empty file (expected a header row and data rows)")
    header = [h.strip() for h in rows[0]]
    if len(rows) < 2:
        raise InputDataError(f"{path}: no data rows below the header")
    wanted = list(required)
    if alternatives:
        chosen = next((alt for alt in alternatives if all(c in header for c in alt)), None)
        if chosen is None:
            sets = " or ".join(", ".join(alt) for alt in alternatives)
            missing = next(c for c in alternatives[0] if c not in header)
            raise InputDataError(f"{path}: missing column '{missing}' (expected {sets})")
        wanted += list(chosen)
    for name in wanted:
        if name not in header:
            raise InputDataError(f"{path}: missing column '{name}' (columns: {', '.join(header)})")
    index = {name: header.index(name) for name in wanted}
    columns = {name: np.empty(len(rows) - 1) for name in wanted}
    for r, row in enumerate(rows[1:], start=2):
        for name, c in index.items():
            cell = row[c].strip() if c < len(row) else ""
            try:
                value = float(cell)
            except ValueError:
                raise InputDataError(
                    f"{path}: row {r}, column '{name}': {cell!r} is not a number"
                ) from None
            if not math.isfinite(value):
                raise InputDataError(f"{path}: row {r}, column '{name}': {cell} is not finite")
            columns[name][r - 2] = value
    return columns


CSV_BLOCK_ROWS = 2000  # rows formatted by one % operation


def write_csv_atomic(path: str | Path, header: list[str], data, progress=None) -> None:
    """Write `data` as CSV, atomically (see `write_atomic`): an (N, len(header)) array, or one
    (N,) column per header name (written block by block, never stacked whole). Each number is
    the shortest text that reads back to the same double (0.6, not 0.59999999999999998).
    `progress(done, total)` is called after each block of rows."""
    columns = list(np.asarray(data, dtype=float).T) if isinstance(data, np.ndarray) else list(data)
    if len(columns) != len(header):
        raise ValueError(f"{len(header)} names for {len(columns)} columns")
    n = len(columns[0]) if columns else 0
    row = ",".join(["%r"] * len(header)) + "\n"

    def body(stream):
        stream.write(",".join(header) + "\n")
        for start in range(0, n, CSV_BLOCK_ROWS):
            block = np.column_stack([c[start:start + CSV_BLOCK_ROWS] for c in columns]).astype(float)
            stream.write((row * len(block)) % tuple(block.ravel().tolist()))
            if progress:
                progress(start + len(block), n)

    write_atomic(path, body)


def write_text_atomic(path: str | Path, text: str) -> None:
    write_atomic(path, lambda stream: stream.write(text))


def write_atomic(path: str | Path, body) -> None:
    """Write through `body(stream)` to a temporary file beside `path`, then rename it onto
    `path`, so that a failing run never leaves a half-written file or spoils an existing one."""
    path = Path(path)
    if path.is_dir():
        raise PedalingError(f"{path}: is a folder, expected a file name for the CSV")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise PedalingError(f"{path}: folder {folder} does not exist")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", newline="", encoding="utf-8") as stream:
            body(stream)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
