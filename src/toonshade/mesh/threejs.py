"""three.js JSON: pick the reader by the document's structure.

* format 3 (``JSONLoader``): ``vertices`` and ``faces`` at the top level;
* format 4 ``Geometry``: the same model under ``data``;
* format 4 ``BufferGeometry``: typed arrays under ``data.attributes``;
* format 4 ``Object`` (``ObjectLoader``): an ``object`` tree with ``geometries``.

``metadata.version`` / ``formatVersion`` are informative only.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

from .errors import ModelError
from .jsonparse import kind, parse_json, reading
from .mesh import Mesh
from .threejs3 import is_format3, read_format3


def read_threejs(data: bytes | dict, name: str, path: Path | None = None) -> Mesh:
    """Read three.js JSON (bytes or an already parsed dict) into a Mesh.

    ``path`` (the model file, when there is one) is where textures named by
    materials are looked for.
    """
    if not isinstance(data, dict):
        data = bytes(data)
    js: Any = data if isinstance(data, dict) else parse_json(data, name)
    with reading(data):
        return _read(js, name, Path(path).parent if path is not None else None)


def _read(js: Any, name: str, folder: Path | None) -> Mesh:
    if not isinstance(js, dict):
        raise ModelError(name, None, f"not three.js JSON: the document is {kind(js)}, not an object")
    if is_format3(js):
        return read_format3(js, name, folder=folder)
    inner = js.get("data")
    if isinstance(inner, dict):
        if "attributes" in inner:
            from .threejs4 import read_buffer_geometry
            return read_buffer_geometry(js, name)
        if is_format3(inner):
            mesh = read_format3(inner, name, "data", folder=folder)
            mesh.source_format = "threejs4-geometry"
            return mesh
    if isinstance(js.get("object"), dict):
        from .threejs4 import read_object
        return read_object(js, name, folder)
    missing = "faces" if "vertices" in js else "vertices" if "faces" in js else None
    if missing:
        raise ModelError(name, None, f"missing key {missing!r} (three.js format 3)")
    raise ModelError(name, None, "not a three.js model: expected 'vertices' and 'faces' (format 3), "
                                 "'data.attributes' (BufferGeometry) or 'object' (Object JSON)")
