"""JSON parsing for model files, and turning JSON values into checked numpy arrays.

``parse_json`` uses orjson when it is installed (several times faster than
the json module on the large number arrays of model files) and reports
invalid JSON with line and column. The ``*_array`` helpers convert JSON
lists to numpy arrays and raise :class:`ModelError` naming the file and the
offending element instead of numpy's own errors.
"""
from __future__ import annotations

import contextvars
import json
from contextlib import contextmanager
from typing import Any, Iterator

import numpy as np

from .errors import ModelError
from .limits import check_json_depth, check_long_number

try:  # orjson is a declared dependency; the json module is the fallback
    import orjson as _orjson
except ImportError:  # pragma: no cover - exercised only without orjson
    _orjson = None

_BOM = b"\xef\xbb\xbf"


def _line_column(text: bytes, pos: int) -> tuple[int, int]:
    pos = max(0, min(pos, len(text)))
    line = text.count(b"\n", 0, pos) + 1
    column = pos - (text.rfind(b"\n", 0, pos) + 1) + 1
    return line, column


def parse_json(data: bytes, name: str) -> Any:
    """Parse JSON bytes; invalid JSON raises ModelError with line and column.

    Like ``JSON.parse`` in the browser, NaN and Infinity literals are refused.
    A UTF-8 byte-order mark is skipped.
    """
    if data.startswith(_BOM):
        data = data[len(_BOM):]
    check_json_depth(data, name)
    if _orjson is not None:
        try:
            return _orjson.loads(data)
        except _orjson.JSONDecodeError:
            pass
    # Python's int() refuses more than 4300 digits, float() reads any: no number is that long
    check_long_number(data, name)
    # Either orjson refused the document, or it is not installed: the json
    # module gives the position (and parses what orjson parses).
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line, column = _line_column(data, exc.start)
        raise ModelError(name, f"line {line}, column {column}",
                         "invalid JSON: not UTF-8 text") from None

    def _refuse_constant(token: str):
        raise ValueError(token)

    try:
        return json.loads(text, parse_constant=_refuse_constant)
    except json.JSONDecodeError as exc:
        raise ModelError(name, f"line {exc.lineno}, column {exc.colno}",
                         f"invalid JSON: {exc.msg}") from None
    except ValueError as exc:                       # NaN / Infinity literal
        token = str(exc)
        at = text.find(token)
        line, column = _line_column(data, len(text[:at].encode("utf-8")) if at >= 0 else 0)
        raise ModelError(name, f"line {line}, column {column}",
                         f"invalid JSON: {token} is not a JSON number") from None
    except RecursionError:
        raise ModelError(name, None, "invalid JSON: nested too deeply") from None


# -- JSON values -> numpy ------------------------------------------------------

# numpy turns true/false into 1/0 silently; looking for them costs a pass over
# every list, skipped while reading a document whose text has no such literal.
_BOOLS_POSSIBLE: contextvars.ContextVar[bool] = contextvars.ContextVar("bools_possible", default=True)


@contextmanager
def reading(data: bytes | dict) -> Iterator[None]:
    """Context for converting the lists of one document (bytes or a dict)."""
    possible = not isinstance(data, (bytes, bytearray)) or b"true" in data or b"false" in data
    token = _BOOLS_POSSIBLE.set(possible)
    try:
        yield
    finally:
        _BOOLS_POSSIBLE.reset(token)


def _has_bool(values: list) -> bool:
    return _BOOLS_POSSIBLE.get() and bool in set(map(type, values))

def _first_bad(values: list, ok) -> int:
    for i, v in enumerate(values):
        if not ok(v):
            return i
    return -1


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def number_array(value: Any, name: str, place: str, *, finite: bool = True) -> np.ndarray:
    """A JSON list of numbers as a float64 array (1-D)."""
    if isinstance(value, np.ndarray):
        arr = value.reshape(-1)
        if arr.dtype.kind not in "iuf":
            raise ModelError(name, place, f"expected numbers, got an array of {arr.dtype}")
        arr = arr.astype(np.float64, copy=False)
    else:
        if not isinstance(value, (list, tuple)):
            raise ModelError(name, place, f"expected a list of numbers, got {_kind(value)}")
        arr = _try_array(value) if len(value) else np.zeros(0)
        if arr is None or arr.dtype.kind not in "iuf" or arr.ndim != 1 or _has_bool(value):
            i = _first_bad(value, _is_number)
            if i >= 0:
                raise ModelError(name, f"{place}[{i}]", f"not a number: {_short(value[i])}")
            # all numbers, some integers beyond int64: read as doubles, as JSON.parse does
            i = _first_bad(value, lambda v: finite_number(v) is not None)
            if i >= 0:
                raise ModelError(name, f"{place}[{i}]", f"{_short(value[i])} is not a finite number")
            arr = np.array([float(v) for v in value])
        arr = arr.astype(np.float64, copy=False)
    if finite and arr.size:
        bad = ~np.isfinite(arr)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ModelError(name, f"{place}[{i}]", f"{arr[i]} is not a finite number")
    return arr


def finite_number(value: Any) -> float | None:
    """A JSON number as a finite float, or None (booleans, strings, NaN,
    infinities and integers too large for a double are not)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    try:
        number = float(value)
    except OverflowError:
        return None
    return number if np.isfinite(number) else None


FLOAT32_MAX = float(np.finfo(np.float32).max)


def check_float32(values: np.ndarray, name: str, place: str, what: str = "") -> None:
    """Every Mesh attribute is float32: refuse finite values beyond its range."""
    big = np.abs(values) > FLOAT32_MAX
    if big.any():
        i = int(np.flatnonzero(big.reshape(-1))[0])
        raise ModelError(name, f"{place}[{i}]", f"{values.reshape(-1)[i]:g} does not fit a 32-bit float{what}")


def int_array(value: Any, name: str, place: str) -> np.ndarray:
    """A JSON list of integers (integral floats accepted) as an int64 array."""
    if isinstance(value, np.ndarray) and value.dtype.kind in "iu":
        if value.dtype == np.uint64 and value.size and value.max() > np.iinfo(np.int64).max:
            i = int(np.argmax(value > np.iinfo(np.int64).max))
            raise ModelError(name, f"{place}[{i}]", f"integer {value.reshape(-1)[i]} is too large")
        return value.reshape(-1).astype(np.int64, copy=False)
    if not isinstance(value, (list, tuple, np.ndarray)):
        raise ModelError(name, place, f"expected a list of integers, got {_kind(value)}")
    if not isinstance(value, np.ndarray) and len(value) == 0:
        return np.zeros(0, dtype=np.int64)
    arr = value if isinstance(value, np.ndarray) else _try_array(value)
    if arr is None or (not isinstance(value, np.ndarray) and _has_bool(value)):
        arr = np.array([None], dtype=object)
    if arr.dtype.kind in "iu" and arr.ndim == 1:
        if arr.dtype == np.uint64:
            return int_array(arr, name, place)
        return arr.astype(np.int64, copy=False)
    if arr.dtype.kind == "f" and arr.ndim == 1:
        bad = ~np.isfinite(arr) | (arr != np.floor(arr)) | (np.abs(arr) > 2.0 ** 62)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ModelError(name, f"{place}[{i}]", f"not an integer: {_short(arr[i].item())}")
        return arr.astype(np.int64)
    seq = list(value.reshape(-1)) if isinstance(value, np.ndarray) else value
    i = _first_bad(seq, lambda v: _is_number(v) and finite_number(v) is not None
                   and float(v) == float(v) // 1 and abs(v) <= 2 ** 62)
    if i < 0:
        raise ModelError(name, place, "expected a flat list of integers")
    raise ModelError(name, f"{place}[{i}]", f"not an integer: {_short(seq[i])}")


def _try_array(value: list) -> np.ndarray | None:
    """np.array of a JSON list, or None where it is ragged (nested lists)."""
    try:
        return np.array(value)
    except (ValueError, TypeError, OverflowError):
        return None


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, dict):
        return "an object"
    if isinstance(value, (list, tuple)):
        return "a list"
    return type(value).__name__


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def short(value: Any) -> str:
    """repr() of a value, cut to 40 characters, for error messages."""
    return _short(value)


def kind(value: Any) -> str:
    """How an unexpected JSON value is described in error messages."""
    return _kind(value)
