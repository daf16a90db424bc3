"""Reading a browser's model bytes in a child process, one read per process, with limits.

Whatever a visitor uploads (or types into the Model tab, or saved in a
workspace) is read by a fresh interpreter that holds nothing else: the
server's threads never parse it. The child sets its own limits once its
imports are done: :data:`READ_CPU_S` seconds of CPU (then the kernel stops
it) and :data:`READ_MEMORY` bytes of address space beyond what its start-up
mapped (an allocation past it fails, and the read is refused as too large); the parent gives up after
:data:`READ_WALL_S` seconds of wall clock, kills the child and says why. A
reader that dies (a crash inside a native library, a kill) takes nobody's
frames with it.

One child is kept ready (started, imports done, waiting), so that a read
starts at once; it is used for one read only, then the next is started.

The child is ``python -m toonshade.studio.reader FD_IN FD_OUT CPU_S MEMORY``:
it receives ``(data, name, side_files, max_triangles, load_options)`` and
answers ``("ok", LoadedModel)`` or ``("error", (source, place, message))`` (source None:
the file's name, which the server knows).
"""
from __future__ import annotations

import logging
import os
import signal
import subprocess
import sys
import threading

from ..mesh.errors import ModelError

log = logging.getLogger("toonshade.studio")

#: CPU seconds one read may use (after the reader's own start-up)
READ_CPU_S = 60
#: bytes of address space a read may map beyond the reader's start-up (its arrays, the reply)
READ_MEMORY = 4 * 1024 ** 3
#: wall-clock seconds the server waits for a read (a reader that sleeps uses no CPU)
READ_WALL_S = 2 * READ_CPU_S
#: threads the reader's numerical libraries may start (each reserves address space)
_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS")


class _Child:
    """One reader process and its two pipes."""

    def __init__(self, cpu_s: float, memory: int):
        from .child import spawn
        env = {**os.environ, **{k: "1" for k in _THREAD_VARS}}
        self.proc, self.conn = spawn("toonshade.studio.reader", str(int(cpu_s)), str(int(memory)), env=env)

    def close(self) -> None:
        self.conn.close()
        if self.proc.poll() is None:
            self.proc.kill()
        try:
            self.proc.wait(5)
        except subprocess.TimeoutExpired:
            log.warning("model reader %s did not exit", self.proc.pid)


class ModelReader:
    """Reads model bytes in child processes (see the module); thread-safe."""

    def __init__(self, cpu_s: float = READ_CPU_S, memory: int = READ_MEMORY, wall_s: float = READ_WALL_S):
        self.cpu_s, self.memory, self.wall_s = cpu_s, memory, wall_s
        self._lock = threading.Lock()
        self._spare: _Child | None = None
        self._closed = False

    def _take(self) -> _Child:
        with self._lock:
            child, self._spare = self._spare, None
        if child is None or child.proc.poll() is not None:
            if child is not None:
                child.close()
            child = _Child(self.cpu_s, self.memory)
        return child

    def prepare_soon(self) -> None:
        """Start the next reader in the background (a read then starts at once)."""
        threading.Thread(target=self._prepare, name="toonshade-reader", daemon=True).start()

    def _prepare(self) -> None:
        """Start the next reader, unless one waits already."""
        with self._lock:
            if self._closed or self._spare is not None:
                return
            self._spare = _Child(self.cpu_s, self.memory)

    def read(self, data: bytes, name: str, side_files=None, max_triangles: int | None = None,
             load_options: dict | None = None):
        """:func:`toonshade.studio.models.load_model` of these arguments, in a reader: its
        LoadedModel, or a ModelError (the file's, or why the reader gave up)."""
        from .workspace import safe_model_name
        name = safe_model_name(name)
        child = self._take()
        try:
            job = (bytes(data), name, side_files, max_triangles, load_options)
            try:
                child.conn.send(job)
                if not child.conn.poll(self.wall_s):
                    raise ModelError(name, None, f"reading it took longer than {self.wall_s:g} s")
                status, value = child.conn.recv()
            except (EOFError, OSError):
                raise ModelError(name, None, self._why(child)) from None
        finally:
            child.close()
            self.prepare_soon()
        if status == "ok":
            from .models import editable_text            # what the Model tab shows is the server's choice
            value.text = editable_text(data, value.name)
            return value
        source, place, message = value
        raise ModelError(source or name, place, message)

    def _why(self, child: _Child) -> str:
        """Why a reader stopped without answering, in words."""
        try:
            code = child.proc.wait(5)
        except subprocess.TimeoutExpired:
            code = None
        if code in (-signal.SIGXCPU, -signal.SIGKILL):
            return f"reading it took more than the studio's {self.cpu_s:g} s of CPU"
        return f"the model reader stopped without an answer (exit {code})"

    def close(self) -> None:
        with self._lock:
            self._closed = True
            spare, self._spare = self._spare, None
        if spare is not None:
            spare.close()


def _limit(cpu_s: int, memory: int) -> None:
    """This process's limits for the read to come (its start-up not counted)."""
    import resource
    used = resource.getrusage(resource.RUSAGE_SELF)
    spent = int(used.ru_utime + used.ru_stime) + 1
    resource.setrlimit(resource.RLIMIT_CPU, (spent + cpu_s, spent + cpu_s + 5))
    try:
        with open("/proc/self/statm") as f:             # pages mapped now: the interpreter and its imports
            mapped = int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:                                     # no /proc (not Linux): the usage so far, in kB
        mapped = used.ru_maxrss * 1024
    resource.setrlimit(resource.RLIMIT_AS, (mapped + memory, mapped + memory))


def main(argv: list[str]) -> int:
    from multiprocessing.connection import Connection
    fd_in, fd_out, cpu_s, memory = (int(a) for a in argv[:4])
    incoming, outgoing = Connection(fd_in, writable=False), Connection(fd_out, readable=False)
    from .models import load_model
    import trimesh                                     # noqa: F401  (most formats go through it)
    # one small read first: what a read imports on first use (a reader, normals, the up
    # rule's hulls) is imported now, before the limits and before a visitor waits
    load_model(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n", "warm.obj")
    _limit(cpu_s, memory)
    too_large = f"too large to read within the studio's {memory / 2 ** 30:.3g} GB of memory"
    try:
        data, name, side_files, max_triangles, load_options = incoming.recv()
    except (EOFError, OSError):
        return 0                                       # the server closed: no read came
    except MemoryError:                                # the bytes alone are past the limit
        outgoing.send(("error", (None, None, too_large)))
        return 0
    try:
        kwargs = {} if max_triangles is None else {"max_triangles": max_triangles}
        model = load_model(data, name, side_files, load_options=load_options, **kwargs)
        model.text = None                              # the Model tab's text is the server's to choose
        reply = ("ok", model)
    except ModelError as exc:
        reply = ("error", (exc.source, exc.place, exc.detail))
    except MemoryError:
        reply = ("error", (name, None, too_large))
    except Exception as exc:                           # noqa: BLE001 - a reader's own failure is the file's
        reply = ("error", (name, None, f"cannot be read ({type(exc).__name__}: {exc})"))
    del data
    try:
        outgoing.send(reply)
    except MemoryError:
        outgoing.send(("error", (name, None, too_large)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
