"""The results file: JSON Lines, one row per finished trial, appended atomically.

Each row is written with one os.write() of a complete line to a file opened with O_APPEND,
then fsync()ed. On a local file system a single write to an O_APPEND file is not interleaved
with other writers' writes, so concurrent writers (the sweep, SLURM array tasks on one
machine) never tear each other's lines, and a process killed at any moment leaves either the
whole line or (at worst, killed inside the kernel's write) a truncated last line, which the
reader skips and a rerun redoes. Rows are keyed by plan.task_key(); a trial is done when
there is a row with status "ok" for its key. Failed trials are recorded with status "failed"
and their error; they are retried on the next run (the latest row for a key wins).
"""
from __future__ import annotations

import json
import math
import os
from typing import Iterable

from .plan import task_key


def _clean(x):
    """JSON has no NaN or infinity: write them as null."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    return x


def encode_row(row: dict) -> bytes:
    line = json.dumps(_clean(row), sort_keys=True, separators=(",", ":"), allow_nan=False)
    if "\n" in line:  # json.dumps escapes newlines inside strings; this cannot happen
        raise ValueError("row encodes to more than one line")
    return (line + "\n").encode("utf-8")


def append_row(path: str, row: dict) -> None:
    """Appends one row: a single os.write of the complete line, O_APPEND, then fsync."""
    _append_bytes(path, encode_row(row))


def append_row_raw(path: str, line: str) -> None:
    """Appends one already-encoded JSON line the same way."""
    _append_bytes(path, (line.rstrip("\n") + "\n").encode("utf-8"))


def _append_bytes(path: str, data: bytes) -> None:
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        n = os.write(fd, data)
        if n != len(data):  # a short write (disk full, quota): the line is torn; say so loudly
            raise OSError(f"short write to {path}: {n} of {len(data)} bytes")
        os.fsync(fd)
    finally:
        os.close(fd)


def repair_tail(path: str) -> bool:
    """If the file's last line is incomplete (a writer killed inside write()), ends it with a
    newline so the next row starts on a line of its own; the torn line is skipped on reading.
    Returns True if a repair was made."""
    try:
        with open(path, "rb") as f:
            f.seek(0, os.SEEK_END)
            if f.tell() == 0:
                return False
            f.seek(-1, os.SEEK_END)
            if f.read(1) == b"\n":
                return False
    except FileNotFoundError:
        return False
    fd = os.open(path, os.O_WRONLY | os.O_APPEND)
    try:
        os.write(fd, b"\n")
        os.fsync(fd)
    finally:
        os.close(fd)
    return True


def load_rows(path: str) -> tuple[list[dict], int]:
    """All parseable rows in file order, and the number of lines skipped as unparseable."""
    rows, bad = [], 0
    try:
        with open(path, "rb") as f:
            for raw in f:
                raw = raw.strip()
                if not raw:
                    continue
                try:
                    row = json.loads(raw)
                    task_key(row)  # must carry a key
                except (ValueError, KeyError, TypeError):
                    bad += 1
                    continue
                rows.append(row)
    except FileNotFoundError:
        pass
    return rows, bad


def latest_by_key(rows: Iterable[dict]) -> dict:
    """key -> the row that counts: the last "ok" row if there is one, else the last row."""
    out: dict = {}
    for row in rows:
        k = task_key(row)
        prev = out.get(k)
        if prev is None or row.get("status") == "ok" or prev.get("status") != "ok":
            out[k] = row
    return out


def done_keys(rows: Iterable[dict]) -> set:
    return {task_key(r) for r in rows if r.get("status") == "ok"}
