"""Internal JSON layer: a strict parser with the protocol's rules, a compact writer, and typed field readers.

The parser is the standard library's, wrapped so that it behaves like the C++ reference (protocol/src/json.cpp):
``NaN``/``Infinity`` are malformed, lone surrogates are malformed, nesting is bounded at 64, a number too large for a
double becomes +-inf (so the field reader can name the field), and integers keep their exact value only within the
int64/uint64 range.  The writer is the standard library's: doubles in shortest round-trip form, as PROTOCOL.md asks;
the bytes may differ from the C++ writer's (``5.0`` for ``5``), which the protocol allows.
"""
from __future__ import annotations

import json
import math
import re
from typing import Any, List, Optional, Sequence

from .errors import DecodeError, ErrorCode

MAX_DEPTH = 64
"""Deepest nesting of arrays and objects the parser accepts."""

_INT64_MIN = -(2**63)
_INT64_MAX = 2**63 - 1
_UINT64_MAX = 2**64 - 1
_SURROGATE = re.compile("[\ud800-\udfff]")


class _NonJson(ValueError):
    pass


def _reject_constant(name: str) -> Any:
    raise _NonJson(f"{name} is not JSON")


def _parse_int(token: str) -> Any:
    # integers keep their exact value within int64/uint64; "-0" stays a negative zero; beyond: a double (maybe inf)
    if token == "-0":
        return -0.0
    if len(token) <= 21:
        value = int(token)
        if _INT64_MIN <= value <= _UINT64_MAX:
            return value
    return float(token)


_DECODER = json.JSONDecoder(parse_constant=_reject_constant, parse_int=_parse_int)


def _check_tree(value: Any, depth: int, strings: bool) -> Optional[str]:
    """Returns why the tree breaks a rule (depth, lone surrogates), or None."""
    if isinstance(value, dict):
        if depth > MAX_DEPTH:
            return f"nesting deeper than {MAX_DEPTH}"
        for k, v in value.items():
            if strings and _SURROGATE.search(k):
                return "lone surrogate in \\u escape"
            t = type(v)
            if t is dict or t is list or (strings and t is str):
                why = _check_tree(v, depth + 1, strings)
                if why:
                    return why
    elif isinstance(value, list):
        if depth > MAX_DEPTH:
            return f"nesting deeper than {MAX_DEPTH}"
        for v in value:
            t = type(v)
            if t is dict or t is list or (strings and t is str):
                why = _check_tree(v, depth + 1, strings)
                if why:
                    return why
    elif strings and isinstance(value, str):
        if _SURROGATE.search(value):
            return "lone surrogate in \\u escape"
    return None


def parse(text: str, what: str = "") -> Any:
    """Parses exactly one JSON value (surrounding whitespace allowed); raises DecodeError(MALFORMED_JSON).

    `what` prefixes the error message (e.g. "datagram: ").
    """
    if not text.strip(" \t\r\n"):
        raise DecodeError(ErrorCode.MALFORMED_JSON, f"{what}malformed JSON at byte 0: empty line")
    try:
        value, end = _DECODER.raw_decode(text, _skip_ws(text, 0))
    except json.JSONDecodeError as e:
        raise DecodeError(ErrorCode.MALFORMED_JSON, f"{what}malformed JSON at byte {e.pos}: {e.msg}") from None
    except (_NonJson, RecursionError, ValueError) as e:
        why = "nesting too deep" if isinstance(e, RecursionError) else str(e)
        raise DecodeError(ErrorCode.MALFORMED_JSON, f"{what}malformed JSON: {why}") from None
    end = _skip_ws(text, end)
    if end != len(text):
        raise DecodeError(ErrorCode.MALFORMED_JSON,
                          f"{what}malformed JSON at byte {end}: unexpected bytes after the JSON value")
    # lone surrogates can only come from \u escapes: look for them only then
    why = _check_tree(value, 1, "\\u" in text or "\\U" in text)
    if why:
        raise DecodeError(ErrorCode.MALFORMED_JSON, f"{what}malformed JSON: {why}")
    return value


def _skip_ws(text: str, pos: int) -> int:
    n = len(text)
    while pos < n and text[pos] in " \t\n\r":
        pos += 1
    return pos


def decode_utf8(data: bytes, what: str = "") -> str:
    """Decodes bytes as strict UTF-8 (no BOM); raises DecodeError(MALFORMED_JSON)."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise DecodeError(ErrorCode.MALFORMED_JSON, f"{what}malformed JSON at byte {e.start}: invalid UTF-8") from None


# writer

def _finite_or_none(value: Any) -> Any:
    if type(value) is float and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_or_none(v) for v in value]
    return value


def format_string(text: str) -> str:
    """Quotes a string: escapes '"', '\\' and control characters, keeps other UTF-8."""
    return json.dumps(text, ensure_ascii=False)


def dumps(value: Any) -> str:
    """Writes a JSON value compactly (doubles in shortest round-trip form, Python's repr); non-finite floats as
    null, as the C++ writer does."""
    try:
        return json.dumps(value, ensure_ascii=False, allow_nan=False, separators=(",", ":"))
    except ValueError:
        return json.dumps(_finite_or_none(value), ensure_ascii=False, allow_nan=False, separators=(",", ":"))


# typed readers (paths are strings such as "demand.crumbs[1].seq")

def type_name(value: Any) -> str:
    """The JSON type of a parsed value, for error messages."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, str):
        return "string"
    if isinstance(value, list):
        return "array"
    if isinstance(value, dict):
        return "object"
    if isinstance(value, (int, float)):
        return "number"
    return "something else"


def fail(code: ErrorCode, path: str, what: str) -> None:
    """Raises DecodeError "<path>: <what>"."""
    raise DecodeError(code, f"{path}: {what}")


def fail_type(path: str, expected: str, value: Any) -> None:
    """Raises bad_field "<path>: expected <expected>, got <type>"."""
    fail(ErrorCode.BAD_FIELD, path, f"expected {expected}, got {type_name(value)}")


_MISSING = object()


def need(obj: dict, key: str, path: str) -> Any:
    """The member `key` (possibly null, which typed readers reject); missing_field when absent."""
    value = obj.get(key, _MISSING)
    if value is _MISSING:
        fail(ErrorCode.MISSING_FIELD, f"{path}.{key}" if path else key, "missing field")
    return value


def find(obj: dict, key: str) -> Any:
    """The member `key`, or None when absent or null (optional fields)."""
    return obj.get(key)


def _number_text(value: Any) -> str:
    if isinstance(value, float):
        if value != value:
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    return str(value)


def read_int(value: Any, path: str, lo: int, hi: int) -> int:
    """An integral number in [lo, hi]; integral floats such as 3.0 count."""
    t = type(value)
    if t is int:
        v = value
        if v > hi:
            fail(ErrorCode.BAD_FIELD, path, f"must be <= {hi}, got {_number_text(value)}")
    elif t is float:
        if not math.isfinite(value):
            fail(ErrorCode.BAD_FIELD, path, "number is not finite")
        if value != math.trunc(value):
            fail(ErrorCode.BAD_FIELD, path, f"expected an integer, got {_number_text(value)}")
        if not (-9223372036854775808.0 <= value < 9223372036854775808.0):
            fail(ErrorCode.BAD_FIELD, path, f"integer out of range, got {_number_text(value)}")
        v = int(value)
    else:
        fail_type(path, "an integer", value)
    if v < lo:
        fail(ErrorCode.BAD_FIELD, path, f"must be >= {lo}, got {v}")
    if v > hi:
        fail(ErrorCode.BAD_FIELD, path, f"must be <= {hi}, got {v}")
    return v


def read_double(value: Any, path: str) -> float:
    """A finite number, as a float."""
    t = type(value)
    if t is float:
        d = value
    elif t is int:
        try:
            d = float(value)
        except OverflowError:
            d = math.inf
    else:
        fail_type(path, "a number", value)
    if not math.isfinite(d):
        fail(ErrorCode.BAD_FIELD, path, "number is not finite")
    return d


def read_bool(value: Any, path: str) -> bool:
    """A boolean."""
    if type(value) is not bool:
        fail_type(path, "a boolean", value)
    return value


def read_string(value: Any, path: str) -> str:
    """A string."""
    if type(value) is not str:
        fail_type(path, "a string", value)
    return value


def read_array(value: Any, path: str, size: Optional[int] = None) -> list:
    """An array, optionally of an exact size."""
    if type(value) is not list:
        fail_type(path, "an array", value)
    if size is not None and len(value) != size:
        fail(ErrorCode.BAD_FIELD, path, f"expected {size} elements, got {len(value)}")
    return value


def read_object(value: Any, path: str) -> dict:
    """An object."""
    if type(value) is not dict:
        fail_type(path, "an object", value)
    return value


def read_doubles(value: Any, path: str, n: int, what: str) -> List[float]:
    """An array of exactly n finite numbers."""
    if type(value) is not list:
        fail_type(path, f"an array of {n} {what}", value)
    if len(value) != n:
        fail(ErrorCode.BAD_FIELD, path, f"expected {n} {what}, got {len(value)}")
    out = []
    for i, v in enumerate(value):
        t = type(v)
        if t is float and v - v == 0.0:  # the fast path: a finite float
            out.append(v)
        else:
            out.append(read_double(v, f"{path}[{i}]"))
    return out


INT_MAX = 2**31 - 1
UINT32_MAX = 2**32 - 1
INT64_MAX = _INT64_MAX
INT64_MIN = _INT64_MIN


def read_robot_id(value: Any, path: str) -> int:
    """A robot id: an integer in [0, INT_MAX]."""
    if type(value) is int and 0 <= value <= INT_MAX:
        return value
    return read_int(value, path, 0, INT_MAX)


def read_datagram_id(value: Any, path: str) -> tuple:
    """A datagram id [sender, seq], as a tuple."""
    pair = read_array(value, path)
    if len(pair) != 2:
        fail(ErrorCode.BAD_FIELD, path, f"expected [sender, seq], got {len(pair)} elements")
    return (read_robot_id(pair[0], f"{path}[0]"), read_int(pair[1], f"{path}[1]", 0, UINT32_MAX))


__all__: Sequence[str] = ["parse", "dumps", "format_string", "decode_utf8", "MAX_DEPTH"]
