"""What `toonshade batch SOURCE...` draws: model files, folders (recursive,
every format ``toonshade.load`` reads), globs, and manifests (``.jsonl`` or
``.csv`` with a ``model`` column and optional per-row overrides)."""
from __future__ import annotations

import csv
import glob
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ToonshadeError, read_text
from ..mesh.load import FORMATS

MODEL_EXTENSIONS = tuple(sorted({ext for exts in FORMATS.values() for ext in exts}))
#: other formats of 3D models: files of these in a folder are named as skipped (textures, URDFs... are not)
OTHER_MODEL_EXTENSIONS = tuple(ext for ext in (".3ds", ".abc", ".blend", ".dxf", ".fbx", ".ifc", ".usd", ".usda",
                                               ".usdc", ".usdz", ".wrl", ".x3d") if ext not in MODEL_EXTENSIONS)
MANIFEST_EXTENSIONS = (".jsonl", ".csv")

#: per-row override columns of a manifest -> what they set
OVERRIDES = {
    "style": "styles (one name, or several split by commas)",
    "styles": "styles (several split by commas)",
    "views": "how many views (azimuths evenly spaced)",
    "elevation": "elevation of the views, degrees",
    "up": "the model's up axis",
    "normals": "auto|file|smooth|flat",
    "crease_angle": "degrees",
    "name": "the output folder's name (instead of the model's stem)",
}


class SourceError(ToonshadeError, ValueError):
    """A source that names nothing, or a manifest row that cannot be read."""


@dataclass
class Entry:
    """One model to draw, with the overrides of its manifest row."""

    path: Path
    overrides: dict = field(default_factory=dict)
    where: str = ""                  # 'manifest.csv: line 4' for error messages


def _check_override(key: str, value, where: str):
    if value is None or value == "":
        return None
    if key in ("style", "styles"):
        if isinstance(value, list):
            value = ",".join(map(str, value))
        names = [v.strip() for v in str(value).split(",") if v.strip()]
        if not names:
            raise SourceError(f"{where}: column '{key}': no style named")
        return names
    if key == "views":
        if isinstance(value, int) and not isinstance(value, bool):
            n = value
        elif isinstance(value, str) and value.strip().isdigit():
            n = int(value)
        else:
            raise SourceError(f"{where}: column 'views': {value!r} is not a whole number")
        if not 1 <= n <= 3600:
            raise SourceError(f"{where}: column 'views': {value!r} must be from 1 to 3600")
        return n
    if key in ("elevation", "crease_angle"):
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise SourceError(f"{where}: column '{key}': {value!r} is not a number") from None
        lo, hi = (-89.9, 89.9) if key == "elevation" else (0.0, 180.0)
        if not (math.isfinite(x) and lo <= x <= hi):
            raise SourceError(f"{where}: column '{key}': {value!r} must be from {lo} to {hi}")
        return x
    if key == "up":
        from ..mesh.orient import UP_AXES
        if str(value).lower() not in UP_AXES:
            raise SourceError(f"{where}: column 'up': {value!r} is not one of {', '.join(UP_AXES)}")
        return str(value).lower()
    if key == "normals":
        from ..mesh.load import NORMALS
        if value not in NORMALS:
            raise SourceError(f"{where}: column 'normals': {value!r} is not one of {', '.join(NORMALS)}")
        return value
    if key == "name":
        name = str(value)
        if "/" in name or "\\" in name or name.startswith(".") or not name.strip():
            raise SourceError(f"{where}: column 'name': {value!r} is not a folder name")
        return name
    raise AssertionError(key)


def _row(record: dict, base: Path, where: str) -> Entry:
    if not isinstance(record, dict):
        raise SourceError(f"{where}: a row is a JSON object with a 'model' key, not {type(record).__name__}")
    unknown = [k for k in record if k != "model" and k not in OVERRIDES]
    if unknown:
        raise SourceError(f"{where}: unknown column {unknown[0]!r} (known: model, {', '.join(OVERRIDES)})")
    model = record.get("model")
    if not isinstance(model, str) or not model.strip():
        raise SourceError(f"{where}: no 'model' (the path of a model file)")
    path = Path(model)
    if not path.is_absolute():
        path = base / path
    overrides = {}
    for key in OVERRIDES:
        value = _check_override(key, record.get(key), where)
        if value is not None:
            overrides["styles" if key == "style" else key] = value
    return Entry(path, overrides, where)


def read_manifest(path: Path) -> list[Entry]:
    """The rows of a JSONL or CSV manifest; model paths are relative to its folder."""
    base = path.parent
    text = read_text(path, SourceError)
    entries = []
    if path.suffix.lower() == ".jsonl":
        for i, line in enumerate(text.splitlines(), 1):
            if not line.strip():
                continue
            try:
                record = json.loads(line)
            except json.JSONDecodeError as exc:
                raise SourceError(f"{path}: line {i}, column {exc.colno}: {exc.msg}") from None
            entries.append(_row(record, base, f"{path}: line {i}"))
    else:
        reader = csv.DictReader(text.splitlines())
        if reader.fieldnames is None or "model" not in [f.strip() for f in reader.fieldnames]:
            raise SourceError(f"{path}: line 1: a CSV manifest needs a 'model' column")
        for i, record in enumerate(reader, 2):
            if None in record:
                raise SourceError(f"{path}: line {i}: more fields than the header has")
            entries.append(_row({k.strip(): (v.strip() if isinstance(v, str) else v)
                                 for k, v in record.items()}, base, f"{path}: line {i}"))
    if not entries:
        raise SourceError(f"{path}: no rows")
    return entries


def _models_in(folder: Path) -> list[Path]:
    """The model files under ``folder`` (hidden ones left out); files of 3D
    formats toonshade does not read are named in one warning."""
    files = sorted(p for p in folder.rglob("*") if p.is_file()
                   and not any(part.startswith(".") for part in p.relative_to(folder).parts))
    other = [p for p in files if p.suffix.lower() in OTHER_MODEL_EXTENSIONS]
    if other:
        import warnings
        kinds = ", ".join(sorted({p.suffix.lower() for p in other}))
        warnings.warn(f"{folder}: skipped {len(other)} file{'s' * (len(other) != 1)} of formats toonshade does "
                      f"not read ({kinds}; the first: {other[0]})", stacklevel=2)
    return [p for p in files if p.suffix.lower() in MODEL_EXTENSIONS]


def expand(sources) -> list[Entry]:
    """SOURCE arguments -> entries, in order (folders and globs sorted); a
    source that names nothing is an error naming it."""
    entries: list[Entry] = []
    for source in sources:
        text = str(source)
        path = Path(text)
        if path.is_dir():
            found = _models_in(path)
            if not found:
                raise SourceError(f"{path}: no model files in this folder (looked for {', '.join(MODEL_EXTENSIONS)})")
            entries += [Entry(p, {}, str(p)) for p in found]
        elif path.is_file():
            if path.suffix.lower() in MANIFEST_EXTENSIONS:
                entries += read_manifest(path)
            else:
                entries.append(Entry(path, {}, str(path)))
        elif glob.has_magic(text):
            found = sorted(Path(p) for p in glob.glob(text, recursive=True))
            models = [p for p in found if p.is_file() and p.suffix.lower() in MODEL_EXTENSIONS]
            if not models:
                raise SourceError(f"{text}: the pattern matches no model files")
            entries += [Entry(p, {}, str(p)) for p in models]
        else:
            raise SourceError(f"{text}: no such file or folder")
    return entries
