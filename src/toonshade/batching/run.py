"""The batch driver: plans every image of a collection, skips what ``resume``
finds done, hands the models to an executor, writes the manifest in order."""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import sys
from pathlib import Path

from ..errors import ToonshadeError, write_atomic
from .sources import Entry, SourceError, expand
from .worker import Frame, Job, longest_first

MANIFEST = "manifest.jsonl"
PARTIAL = MANIFEST + ".partial"
#: the names OUTDIR's own files take: no model's folder is called so
RESERVED = (MANIFEST, PARTIAL)
FORMATS = ("png", "svg")
DEFAULT_SIZE = (512, 512)
DEFAULT_VIEWS = 4
DEFAULT_ELEVATION = 20.0


class BatchError(ToonshadeError, ValueError):
    """A bad batch option (names it)."""


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _jsonable(value):
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    if hasattr(value, "tolist"):
        return value.tolist()
    return str(value)


def style_parameters(style) -> dict:
    """Every parameter of a style, JSON-ready (nested tables included)."""
    return _jsonable(style)


class _Encoded:
    """JSON text of a batch's rows and keys (the text ``json.dumps(data,
    sort_keys=True)`` gives) with each style's parameters, the bulk of a row,
    encoded once per style rather than once per image: the driver shares the
    cores with the workers, and re-encoding them cost it ~1 ms an image."""

    def __init__(self):
        self._styles: dict[int, tuple] = {}      # id(style) -> (style: keeps the id its own, parameters)
        self._text: dict[int, str] = {}          # id(parameters) -> their JSON text

    def parameters(self, style) -> dict:
        """:func:`style_parameters` of ``style``: the same object for the same style."""
        got = self._styles.get(id(style))
        if got is None:
            params = style_parameters(style)
            got = self._styles[id(style)] = (style, params)
            self._text[id(params)] = json.dumps(params, sort_keys=True)
        return got[1]

    def dumps(self, data: dict, key: str, default=None) -> str:
        """``json.dumps(data, sort_keys=True, default=default)``; ``data[key]``'s
        text from the cache when it is parameters this object made."""
        text = self._text.get(id(data.get(key)))
        if text is None:
            return json.dumps(data, sort_keys=True, default=default)
        parts = {k: text if k == key else json.dumps(v, sort_keys=True, default=default) for k, v in data.items()}
        return "{" + ", ".join(f"{json.dumps(k)}: {parts[k]}" for k in sorted(parts)) + "}"


def _num(x: float) -> str:
    return f"{int(round(x)):03d}" if abs(x - round(x)) < 1e-9 else f"{x:07.3f}"


def view_name(azimuth: float, elevation: float) -> str:
    el = int(round(elevation)) if abs(elevation - round(elevation)) < 1e-9 else round(elevation, 3)
    return f"az{_num(azimuth)}_el{el}"


def plan_views(n: int, elevation: float):
    """``n`` views with azimuths evenly spaced from 0 (the front), at ``elevation``."""
    from ..camera_json import ViewCamera
    views = []
    for i in range(n):
        az = 360.0 * i / n
        views.append((view_name(az, elevation), ViewCamera(az, elevation), {"azimuth": az, "elevation": elevation}))
    return views


def _resolve_styles(names, settings):
    from ..styles import apply_overrides, resolve_style
    out = []
    for name in names:
        style = apply_overrides(resolve_style(name), settings) if settings else resolve_style(name)
        label = Path(name).stem if (name.endswith(".toml") or os.sep in name) else name
        out.append((label, style))
    return out


def _stems(entries: list[Entry]) -> list[str]:
    """Output folder names: the model's stem (or its row's ``name``); stems
    that two different models share get the start of their path's hash. A
    stem is never a dot name ('...obj' would make '..': out of OUTDIR) nor the
    manifest's; a ``name`` two different models are given is refused."""
    def folder(stem: str) -> str:
        stem = stem.lstrip(".") or "model"
        return f"{stem}-model" if stem in RESERVED else stem
    named: dict[str, tuple[str, str]] = {}
    for e in entries:
        name = e.overrides.get("name")
        if name:
            where, model = named.setdefault(name, (e.where, str(e.path.resolve())))
            if model != str(e.path.resolve()):
                raise SourceError(f"{e.where}: name {name!r} is already {where}'s, another model's "
                                  "(their images would overwrite each other)")
            if name in RESERVED:
                raise SourceError(f"{e.where}: name {name!r} is the manifest's own file name")
    stems = [e.overrides.get("name") or folder(e.path.stem) for e in entries]
    paths: dict[str, set] = {}
    for stem, e in zip(stems, entries):
        paths.setdefault(stem, set()).add(str(e.path.resolve()))
    out = []
    for stem, e in zip(stems, entries):
        if len(paths[stem]) > 1 and not e.overrides.get("name"):
            stem = f"{stem}-{hashlib.sha256(str(e.path.resolve()).encode()).hexdigest()[:8]}"
        out.append(stem)
    return out


def _read_rows(outdir: Path) -> dict:
    """(model, stem, style, view) -> row of an earlier run's manifest (and of its
    partial manifest, when it was cut off)."""
    rows = {}
    for name in RESERVED:
        path = outdir / name
        if not path.is_file():
            continue
        for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue                              # a line cut short when the run was killed
            if isinstance(row, dict) and row.get("style") is not None:
                rows[(row.get("model"), row.get("stem"), row.get("style"), row.get("view"))] = row
    return rows


def _write_atomic(path: Path, lines) -> None:
    def write(f):
        for line in lines:
            f.write(line.encode("utf-8") + b"\n")
    write_atomic(path, write, ToonshadeError)


def batch(sources, outdir, *, styles=("cel",), views: int = DEFAULT_VIEWS, elevation: float = DEFAULT_ELEVATION,
          cameras=None, size=DEFAULT_SIZE, formats=("png",), aov=(), workers: int | None = None,
          resume: bool = False, ray: str | None = None, gpus_per_worker: float = 0.0, settings=(),
          normals=None, crease_angle=None, up=None, max_triangles=None, strict=False, progress=None, executor=None,
          stats: list | None = None, png_level: int | None = None) -> list[dict]:
    """Render a collection; returns the manifest rows (also written to
    ``OUTDIR/manifest.jsonl``), one per image in order (model, style, view),
    a failed one with its ``error``. Images go to
    ``OUTDIR/<model-stem>/<style>/<view>.png`` (``.svg``; AOVs
    ``<view>.depth.png``, ``.normal.png``, ``.mask.png``).

    ``sources``: model files, folders, globs, JSONL/CSV manifests. ``styles``:
    names or style files. ``views`` azimuths at ``elevation`` degrees, or
    ``cameras`` (a file of camera records). ``formats``: png and/or svg.
    ``aov``: depth, normal, mask. ``workers``: processes (None: the cores;
    0: in this process). ``resume``: keep images an earlier run made with
    the same model bytes and parameters. ``ray``: 'auto' (a local Ray) or a
    cluster address. ``progress``: a tqdm bar (None: when stderr is a
    terminal). ``strict``: refuse models with faults that can be left out
    (``toonshade.load(strict=)``). ``stats``: a list that gets each job's worker stats.
    ``png_level``: zlib level of the PNGs (None: :data:`toonshade.image.PNG_LEVEL`, the fast one; 9: smallest;
    the pixels are the same)."""
    from ..camera_json import camera_record, read_cameras
    from ..mesh.limits import MAX_TRIANGLES
    from ..render import parse_size
    from .aov import AOVS
    if isinstance(sources, (str, os.PathLike)):
        sources = [sources]
    if not sources:
        raise BatchError("no SOURCE given (model files, folders, globs or manifests)")
    if isinstance(styles, str):
        styles = [s for s in styles.split(",") if s]
    if isinstance(formats, str):
        formats = [s for s in formats.split(",") if s]
    if isinstance(aov, str):
        aov = [s for s in aov.split(",") if s]
    formats = tuple(f.lower() for f in formats)
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise BatchError(f"--formats {','.join(formats)}: use png and/or svg")
    aov = tuple(a.lower() for a in aov)
    bad = [a for a in aov if a not in AOVS]
    if bad:
        raise BatchError(f"--aov {bad[0]!r}: use any of {', '.join(AOVS)}")
    size = parse_size(size)
    if png_level is None:
        from ..image import PNG_LEVEL as png_level
    if not isinstance(png_level, int) or not 0 <= png_level <= 9:
        raise BatchError(f"--png-level {png_level!r}: 0 to 9")
    if not isinstance(views, int) or views < 1:
        raise BatchError(f"--views {views!r}: at least 1")
    if not -90 < float(elevation) < 90:
        raise BatchError(f"--elevation {elevation}: between -90 and 90 degrees")
    outdir = Path(outdir)
    entries = expand(sources)
    default_styles = _resolve_styles(list(styles), settings)
    fixed_views = None
    if cameras is not None:
        fixed_views = [(name, cam, {"camera_file": str(cameras), "name": name}) for name, cam, _ in read_cameras(cameras)]
    stems = _stems(entries)
    from .. import __version__
    old = _read_rows(outdir) if resume else {}
    jobs: list[Job] = []
    plan: list[tuple[Entry, list]] = []      # entry, [(row, None) done | (None, job index) to draw]
    style_cache: dict = {}
    encoded = _Encoded()
    for index, (entry, stem) in enumerate(zip(entries, stems)):
        model = str(entry.path)
        try:
            sha = file_sha256(entry.path)
            model_bytes = entry.path.stat().st_size
        except OSError as exc:
            sha, model_bytes, read_error = None, 0, f"{model}: cannot read: {exc.strerror or exc}"
        else:
            read_error = None
        ov = entry.overrides
        if "styles" in ov:
            key = tuple(ov["styles"])
            if key not in style_cache:
                try:
                    style_cache[key] = _resolve_styles(list(key), settings)
                except ToonshadeError as exc:
                    raise SourceError(f"{entry.where}: {exc}") from None
            entry_styles = style_cache[key]
        else:
            entry_styles = default_styles
        if fixed_views is not None and ("views" in ov or "elevation" in ov):
            raise SourceError(f"{entry.where}: 'views'/'elevation' and --cameras go one at a time")
        entry_views = fixed_views or plan_views(ov.get("views", views), ov.get("elevation", float(elevation)))
        load = {"max_triangles": max_triangles or MAX_TRIANGLES, "crease_angle": ov.get("crease_angle", crease_angle),
                "up": ov.get("up", up)}
        if strict:                            # (only where asked: a lenient run keeps the keys it always had)
            load["strict"] = True
        by_load: dict[str, Job] = {}          # one job per way of loading (thesis loads r73's normals)
        slots = []
        for style_name, style in entry_styles:
            from ..mesh.load import normals_for
            load_kwargs = dict(load, normals=normals_for(ov.get("normals", normals), style))
            load_key = json.dumps(load_kwargs, sort_keys=True)
            job = by_load.get(load_key)
            if job is None:
                job = by_load[load_key] = Job(len(jobs), model, load_kwargs, str(outdir), size, formats, aov,
                                              png_level=png_level, model_bytes=model_bytes)
                jobs.append(job)
            params = encoded.parameters(style)
            for vname, view, vspec in entry_views:
                if "camera_file" not in vspec:
                    spec = vspec
                else:
                    spec = dict(vspec, camera=camera_record(view, *size))
                files = {}
                base = f"{stem}/{style_name}/{vname}"
                for fmt in formats:
                    files[fmt] = f"{base}.{fmt}"
                for name in aov:
                    files[name] = f"{base}.{name}.png"
                key_data = {"model_sha256": sha, "load": load_kwargs, "style": params, "view": spec,
                            "size": list(size), "formats": list(formats), "aov": list(aov), "png_level": png_level,
                            "toonshade": __version__}
                params_hash = hashlib.sha256(encoded.dumps(key_data, "style", str).encode()).hexdigest()
                # (the style's parameters join the row in this process: a worker has no use for them)
                row = {"model": model, "model_sha256": sha, "stem": stem, "style": style_name,
                       "view": vname, "view_spec": spec, "size": list(size),
                       "load": load_kwargs, "params_hash": params_hash}
                key = (model, stem, style_name, vname)
                prev = old.get(key)
                if (prev is not None and prev.get("error") is None and prev.get("params_hash") == params_hash
                        and prev.get("files") and all((outdir / f).is_file() for f in prev["files"].values())):
                    slots.append((prev, None))
                    continue
                if read_error is not None:
                    slots.append((dict(row, style_parameters=params, error=read_error, files={}, seconds=0.0), None))
                    continue
                slots.append((None, job.index))
                job.frames.append(Frame(style_name, style, vname, view, row, files))
        plan.append((entry, slots))
    jobs = [j for j in jobs if j.frames]
    outdir.mkdir(parents=True, exist_ok=True)
    total = sum(len(j.frames) for j in jobs)
    bar = progress if progress not in (False, True) else None
    own_bar = False
    if bar is not None and hasattr(bar, "total"):
        bar.total = total
        bar.refresh()
    if (progress is True or progress is None and sys.stderr.isatty()) and total:
        from tqdm import tqdm
        bar = tqdm(total=total, unit="img", desc="toonshade batch", dynamic_ncols=True, smoothing=0.1)
        own_bar = True
    done: dict[int, list[dict]] = {}
    lines: dict[int, str] = {}                       # id(row) -> its line (the journal's, the manifest's)
    by_index = {j.index: j for j in jobs}
    partial = outdir / PARTIAL
    from .executor import make_executor
    ex = executor if executor is not None else make_executor(workers, ray, gpus_per_worker)
    try:
        with open(partial, "a", encoding="utf-8") as log:
            for index, rows, st in ex.results(longest_first(jobs)):     # the manifest is put in order below
                done[index] = rows
                for frame, row in zip(by_index[index].frames, rows):   # rows come back in frame order
                    row["style_parameters"] = encoded.parameters(frame.style)      # encoded once, here
                    lines[id(row)] = line = encoded.dumps(row, "style_parameters")
                    log.write(line + "\n")
                log.flush()
                if stats is not None:
                    stats.append(st)
                if bar is not None:
                    bar.update(len(rows))
    finally:
        if executor is None:
            ex.close()
        if own_bar:
            bar.close()
    by_job = {j.index: iter(done.get(j.index, [])) for j in jobs}
    out_rows = []
    for entry, slots in plan:
        for row, job_index in slots:
            out_rows.append(row if row is not None else next(by_job[job_index]))
    _write_atomic(outdir / MANIFEST, (lines.get(id(r)) or encoded.dumps(r, "style_parameters") for r in out_rows))
    partial.unlink(missing_ok=True)
    return out_rows


def counts(rows: list[dict], stats: list[dict]) -> str:
    """One line of what a run did: images rendered (``stats``: its jobs'
    worker stats), kept from an earlier run (``--resume``), failed."""
    failed = sum(1 for r in rows if r.get("error"))
    rendered = sum(int(st.get("images", 0)) for st in stats)
    return (f"{len(rows)} images: {rendered} rendered, {len(rows) - rendered - failed} kept from an earlier run, "
            f"{failed} failed")


def warned(rows: list[dict]) -> list[str]:
    """Each model's warnings (from reading or drawing it) once: 'MODEL: message'."""
    out: dict[str, None] = {}
    for r in rows:
        for w in r.get("warnings") or ():
            out[w if w.startswith(Path(r["model"]).name) else f"{r['model']}: {w}"] = None
    return list(out)


def summary(rows: list[dict]) -> str | None:
    """One line about the failures, or None when every image was drawn."""
    failed = [r for r in rows if r.get("error")]
    if not failed:
        return None
    models = len({r["model"] for r in failed})
    first = failed[0]
    return (f"{len(failed)} of {len(rows)} images failed ({models} model{'s' * (models != 1)}); "
            f"first: {first['error'] if first['error'].startswith(first['model']) else first['model'] + ': ' + first['error']}")
