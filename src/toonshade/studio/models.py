"""Models in the studio: reading the Model tab's text or an upload, and what the tab shows."""
from __future__ import annotations

import hashlib
import io
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..mesh import Mesh, ModelError, load
from ..mesh.load import AUTO_CREASE_ANGLE
from ..mesh.sidefiles import CapturedFiles, FolderFiles, no_side_files
from .config import DEFAULT_MAX_TRIANGLES
from .workspace import safe_model_name

#: models whose text is larger than this are summarised in the Model tab, not shown: the
#: editor sends its whole text in one message, and NiceGUI's page drops a message over
#: 1 MB (the text JSON-escaped: a newline, a quote or a backslash takes two characters)
EDITABLE_LIMIT = 800_000
TEXT_FORMATS = {".json", ".js", ".obj", ".ply", ".stl", ".off", ".gltf"}
LOAD_KEYS = ("normals", "crease_angle", "up")     # the toonshade.load options a model is read with




@dataclass
class LoadedModel:
    mesh: Mesh
    name: str                 # display name (a file name, never a server path)
    key: str                  # content hash and load options: the render process caches meshes by it
    size: int                 # bytes of the source
    text: str | None          # editable text, or None when summarised
    notes: list[str] = field(default_factory=list)   # the readers' warnings (e.g. a material library not found)
    #: the side files (an OBJ's material library and textures...) that the file named when the server
    #: opened it itself (a shipped example, the command line's MODEL), read into memory then, from that
    #: file's own folder. The Model tab's edited text of such a model may name these and nothing else;
    #: uploads and anything else a browser sends have none. Never filled from a browser's bytes.
    side_files: CapturedFiles | None = None
    digest: str = ""          # the source's content hash (sha256)
    #: the ``toonshade.load`` options it was read with (normals, crease_angle, up: see model_options)
    load: dict = field(default_factory=dict)
    file_up: str = "y"        # the up axis ``up=None`` gives (mesh.orient.default_up)
    #: the file's animation clips (a :class:`toonshade.motion.Animation`: Animate plays its first, as
    #: ``toonshade animate`` does); None when the file has none
    animation: Any = None


def load_model(data: bytes, name: str, side_files: CapturedFiles | None = None,
               max_triangles: int = DEFAULT_MAX_TRIANGLES, load_options: dict | None = None) -> LoadedModel:
    """Read model bytes named ``name`` (its extension picks the reader); raises ModelError.

    Nothing is read from the server's disk: side files come from ``side_files``
    only (those captured when the server opened the model itself), else none.
    ``load_options``: ``toonshade.load``'s normals / crease_angle / up, already checked
    (:meth:`~toonshade.studio.model_options.ModelOptions.load_kwargs`)."""
    return _load(data, safe_model_name(name), side_files if side_files is not None else no_side_files,
                 side_files, max_triangles, load_options)


def open_server_model(path: Path, max_triangles: int = DEFAULT_MAX_TRIANGLES,
                      load_options: dict | None = None) -> tuple[LoadedModel, bytes]:
    """A model file the server opens itself: the side files it names, from its own folder only,
    are read now and kept in memory (:attr:`LoadedModel.side_files`). Returns (model, its bytes)."""
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ModelError(path.name, None, f"cannot read the model: {exc.strerror or exc}") from None
    folder = FolderFiles(path.parent)
    model = _load(data, safe_model_name(path.name), folder, None, max_triangles, load_options)
    model.side_files = CapturedFiles(folder.served)
    return model, data


def _load(data: bytes, name: str, lookup, captured: CapturedFiles | None, max_triangles: int,
          load_options: dict | None = None) -> LoadedModel:
    options = {key: (load_options or {}).get(key) for key in LOAD_KEYS}
    if options["normals"] is None:           # load()'s own default, spelled out (one key per mesh drawn)
        options["normals"] = "smooth" if options["crease_angle"] is not None else "auto"
    stream = io.BytesIO(data)
    stream.name = name                       # load() names the file by it and picks the format from it
    with warnings.catch_warnings(record=True) as caught:     # shown in the Model tab instead
        warnings.simplefilter("always")
        try:
            mesh = load(stream, side_files=lookup, max_triangles=max_triangles, **options)
        except ModelError:
            raise
        except RecursionError:
            raise ModelError(name, None, "nested too deeply to be read") from None
        except MemoryError:
            raise ModelError(name, None, "too large to be read in memory") from None
        except Exception as exc:             # noqa: BLE001 - a reader's own failure is still the file's problem
            raise ModelError(name, None, f"cannot be read ({type(exc).__name__}: {str(exc)[:200]})") from exc
    if mesh.triangle_count == 0:
        raise ModelError(name, None, "the model has no triangles to draw")
    if mesh.triangle_count > max_triangles:  # a reader that does not check the limit itself
        raise ModelError(name, None, f"{mesh.triangle_count:,} triangles, more than the studio's limit "
                                     f"of {max_triangles:,} (--max-triangles)")
    digest = hashlib.sha256(data).hexdigest()
    notes = [str(w.message) for w in caught]
    animation = _clips(data, name, lookup, max_triangles, notes) if mesh.source_format in ("gltf", "glb") else None
    return LoadedModel(mesh=mesh, name=name, key=mesh_key(digest, options), size=len(data),
                       text=editable_text(data, name), notes=notes,
                       side_files=captured, digest=digest, load=options,
                       file_up=mesh.up.default if mesh.up is not None else "y", animation=animation)


#: the frame rate the studio frames a clip at (its box of poses; the render process reuses it)
CLIP_FPS = 30.0


def _clips(data: bytes, name: str, lookup, max_triangles: int, notes: list[str]):
    """The glTF's clips as an Animation, or None; a rig that cannot be played is a note (the
    still stands)."""
    from ..mesh.gltf_rig import read_rig
    from ..mesh.limits import applying
    from ..mesh.sidefiles import serving
    from ..motion import Animation
    try:
        with applying(max_triangles), serving(lookup):
            rig = read_rig(data, name)
        if not rig.clips:
            return None
        anim = Animation(rig, Path(name).stem)
        for clip in range(len(rig.clips)):     # framed here, in the reader's limits, not in the render process
            anim.bounds(clip, CLIP_FPS)
        return anim
    except ModelError as exc:
        notes.append(f"its animation cannot be played: {exc}")
        return None


def mesh_key(digest: str, options: dict) -> str:
    """The render process's key of a mesh: its bytes and the options it was loaded with."""
    tag = "|".join(f"{k}={options.get(k)!r}" for k in LOAD_KEYS)
    return f"{digest}:{hashlib.sha256(tag.encode()).hexdigest()[:16]}"


_RELEASED: list[LoadedModel] = []


def released_model() -> LoadedModel:
    """A one-triangle stand-in a closed tab holds instead of its model (so that its memory is freed)."""
    if not _RELEASED:
        _RELEASED.append(load_model(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "released.obj"))
    return _RELEASED[0]


def editable_text(data: bytes, name: str) -> str | None:
    """The model's text for the Model tab, or None for binary or large models."""
    if len(data) > EDITABLE_LIMIT or Path(name).suffix.lower() not in TEXT_FORMATS:
        return None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return None                          # binary PLY/STL
    return text if "\x00" not in text else None


def summary(model: LoadedModel) -> str:
    m = model.mesh
    lo, hi = m.bounds()
    size = f"{model.size / 1e6:.1f} MB" if model.size >= 1e5 else f"{model.size / 1e3:.1f} kB"
    why = ("too large to edit here" if model.size > EDITABLE_LIMIT
           else "a binary file" if Path(model.name).suffix.lower() not in TEXT_FORMATS or model.text is None
           else "")
    lines = [
        f"{model.name} ({m.source_format or Path(model.name).suffix.lstrip('.')}, {size}{', ' + why if why else ''})",
        f"{m.vertex_count:,} vertices, {m.triangle_count:,} triangles",
        f"attributes: {', '.join(m.attributes())}",
        f"materials: {len(m.materials)}",
        f"normals: {describe_normals(model)}; up: {model.load.get('up') or model.file_up}"
        f"{'' if model.load.get('up') else ' (as the file says)'}",
        "bounds: " + " .. ".join("(" + ", ".join(f"{v:.3g}" for v in corner) + ")" for corner in (lo, hi)),
    ]
    return "\n".join(lines)


def describe_normals(model: LoadedModel) -> str:
    """The normals a model was loaded with, in words (the Model tab)."""
    normals = model.load.get("normals") or "auto"
    angle = model.load.get("crease_angle")
    if normals == "auto":
        return ("from the file" if model.mesh.normals_from_file
                else f"auto: smooth, split at {AUTO_CREASE_ANGLE if angle is None else angle:g}° (the file has none, or only its faces' own)")
    if normals == "smooth":
        return f"smooth, split at {180.0 if angle is None else angle:g}°"
    return {"file": "as the file has them (flat where it has none)", "flat": "flat"}.get(normals, normals)


def language_for(name: str) -> str | None:
    """The CodeMirror language of a model's text."""
    return "JSON" if Path(name).suffix.lower() in {".json", ".js", ".gltf"} else None
