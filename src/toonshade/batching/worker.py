"""The work of one batch worker, whatever runs it (a local process or a Ray
actor: :mod:`toonshade.batching.executor`): one Renderer for its life, each
model loaded once and every style and view of it drawn, PNG encoding and
writing on a thread of its own while the next frame renders."""
from __future__ import annotations

import os
import resource
import warnings
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import one_line


@dataclass
class Frame:
    """One image of a model: a style from a view."""

    style_name: str
    style: object                     # a Style
    view_name: str
    view: object                      # a ViewCamera (fit from a direction) or a Camera (from a file)
    row: dict                         # the manifest row so far (the driver's: model, style, view; it adds
                                      # the style's parameters to what comes back)
    files: dict                       # kind -> path relative to the output folder


@dataclass
class Job:
    """One model and its frames."""

    index: int
    model: str
    load: dict
    root: str                         # the output folder
    size: tuple
    formats: tuple
    aovs: tuple
    frames: list = field(default_factory=list)
    png_level: int | None = None      # zlib level of the PNGs (None: image.PNG_LEVEL)
    model_bytes: int = 0              # the model file's size: what cost() guesses the per-model work from

    def cost(self) -> float:
        """A guess at the job's work, to hand out the longest first (so that no
        worker is left with a big model while the others are idle): its frames,
        each dearer by the model's share of per-model work (loading, normals,
        line topology grow with the triangles; ~1 MB is a 50k-triangle binary PLY)."""
        return len(self.frames) * (1.0 + self.model_bytes / 1e6)


def longest_first(jobs: list[Job]) -> list[Job]:
    """The jobs by :meth:`Job.cost`, the dearest first (ties in their order)."""
    return sorted(jobs, key=lambda j: -j.cost())


def usable_cores() -> int:
    """The cores this process may run on (its affinity: taskset, a cpuset), else the machine's."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def worker_threads(workers: int, cores: int | None = None) -> str:
    """LP_NUM_THREADS for one of ``workers`` processes sharing ``cores`` (default:
    :func:`usable_cores`): "0" (llvmpipe rasterises in the drawing thread, no
    threads of its own to hand tiles to and wait for) when a worker has two
    cores or fewer, which its drawing thread and its PNG thread fill; else the
    cores shared out. (2 cores, llvmpipe: one worker with 0 drew ~10% more
    images/s than with 2, and for less CPU per image; two workers with 0 spend
    less CPU per image than with 1.)"""
    cores = cores or usable_cores()
    share = cores // max(1, workers)
    return "0" if share <= 2 else str(share)


def rss_mb() -> float:
    """This process's resident memory now, MiB (Linux /proc), else its peak."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2 ** 20
    except (OSError, ValueError, IndexError):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


class Worker:
    """Draws jobs. Create it in the process that uses it (it opens a GL context)."""

    def __init__(self, threads: str | None = None, gl: str | None = None):
        if threads is not None and "LP_NUM_THREADS" not in os.environ:
            os.environ["LP_NUM_THREADS"] = threads     # read by llvmpipe when the context is made
        if gl is not None:
            os.environ["TOONSHADE_GL"] = gl
        self._renderer = None
        self._aov = None
        self._encoder = ThreadPoolExecutor(max_workers=1, thread_name_prefix="toonshade-encode")
        self.frames = 0

    @property
    def renderer(self):
        if self._renderer is None:
            from ..render import Renderer
            self._renderer = Renderer(64, 64)
        return self._renderer

    def run(self, job: Job) -> tuple[int, list[dict], dict]:
        """(job index, manifest rows in the job's frame order, stats: pid, rss_mb, load/render/encode
        seconds, lp_threads: the LP_NUM_THREADS llvmpipe was given, cpu_s: this process's CPU
        time so far, all its threads, its start included)."""
        from ..camera import check_extent
        from ..mesh.load import load
        stats = {"pid": os.getpid(), "load": 0.0, "render": 0.0, "encode": 0.0, "images": 0,
                 "lp_threads": os.environ.get("LP_NUM_THREADS")}
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings(record=True) as caught:    # the model's own: in each of its rows
                warnings.simplefilter("always")
                mesh = load(job.model, **job.load)
            load_notes = sorted({one_line(w.message) for w in caught})
            check_extent(mesh, job.model)
        except Exception as exc:                                   # a row with its error; the batch goes on
            stats["load"] = time.perf_counter() - t0
            stats["rss_mb"] = rss_mb()
            stats["cpu_s"] = time.process_time()
            return job.index, [dict(f.row, error=_error(exc), files={}, seconds=0.0) for f in job.frames], stats
        load_s = time.perf_counter() - t0
        stats["load"] = load_s
        pending = []
        for frame in job.frames:
            pending.append(self._frame(mesh, job, frame, load_s / max(1, len(job.frames)), stats))
        rows = []
        for row, futures in pending:
            for fut in futures:
                try:
                    stats["encode"] += fut.result()
                except Exception as exc:
                    if row.get("error") is None:
                        row["error"] = _error(exc)
            row["seconds"] = round(row["seconds"] + sum(f.result() for f in futures if f.exception() is None), 6)
            if row.get("error") is not None:
                _remove(job.root, row.get("files", {}))
                row["files"] = {}
            else:
                stats["images"] += 1
            if load_notes:
                row["warnings"] = sorted(set(load_notes) | set(row.get("warnings", ())))
            rows.append(row)
        try:
            self.renderer.invalidate(mesh)                         # memory stays flat over the batch
        except Exception:
            pass
        stats["rss_mb"] = rss_mb()
        stats["cpu_s"] = time.process_time()
        return job.index, rows, stats

    def _frame(self, mesh, job: Job, frame: Frame, load_share: float, stats: dict):
        from ..camera_json import camera_record
        r = self.renderer
        row = dict(frame.row, triangles=int(len(mesh.indices)), error=None)
        t0 = time.perf_counter()
        futures = []
        root = Path(job.root)
        caught = warnings.catch_warnings(record=True)
        seen = caught.__enter__()
        warnings.simplefilter("always")
        try:
            cam, model, _ = r.scene_camera(mesh, frame.style, camera=frame.view, size=job.size)
            row["camera"] = camera_record(cam, job.size[0], job.size[1], model)
            files = dict(frame.files)
            if "png" in job.formats:
                img = r.render(mesh, style=frame.style, camera=cam, size=job.size)
                from ..image import save_png
                futures.append(self._encoder.submit(_timed, save_png, img, root / files["png"], job.png_level))
            if "svg" in job.formats:
                from ..export.svg import style_svg_options, svg_text, write_text_atomic
                opts = style_svg_options(frame.style)
                strokes = r.strokes(mesh, frame.style, camera=cam, size=job.size,
                                    hidden=opts.get("hidden", "off") != "off")
                text, _ = svg_text(strokes, job.size, **opts)
                (root / files["svg"]).parent.mkdir(parents=True, exist_ok=True)     # (no PNG may have made it)
                futures.append(self._encoder.submit(_timed, write_text_atomic, text, root / files["svg"]))
            if job.aovs:
                from ..image import save_png
                from .aov import AOV_FILTERS, AovPass, depth_scale, encode_aov
                if self._aov is None:
                    self._aov = AovPass(r)
                data = self._aov.render(mesh, model, cam, job.size)
                scale = depth_scale(cam.far)
                if "depth" in job.aovs:
                    row["depth_scale"] = scale
                for name in job.aovs:
                    futures.append(self._encoder.submit(_timed, lambda n=name, p=root / files[name]:
                                                        save_png(encode_aov(n, data, scale), p, job.png_level,
                                                                       AOV_FILTERS[n])))
            row["files"] = files
        except Exception as exc:
            row["error"] = _error(exc)
            row.setdefault("files", dict(frame.files))
        finally:
            caught.__exit__(None, None, None)
        messages = sorted({one_line(w.message) for w in seen})
        if messages:
            row["warnings"] = messages
        render_s = time.perf_counter() - t0
        stats["render"] += render_s
        row["seconds"] = render_s + load_share
        self.frames += 1
        return row, futures

    def close(self) -> None:
        self._encoder.shutdown(wait=True)
        if self._aov is not None:
            self._aov.release()
        if self._renderer is not None:
            self._renderer.close()


def _timed(fn, *args) -> float:
    t0 = time.perf_counter()
    fn(*args)
    return time.perf_counter() - t0


def _error(exc: BaseException) -> str:
    text = str(exc) or type(exc).__name__
    from ..errors import ToonshadeError
    return one_line(text if isinstance(exc, ToonshadeError) else f"{type(exc).__name__}: {text}", 500)


def _remove(root: str, files: dict) -> None:
    """A failed frame leaves none of its files (nothing half-done)."""
    for rel in files.values():
        try:
            (Path(root) / rel).unlink(missing_ok=True)
        except OSError:
            pass
