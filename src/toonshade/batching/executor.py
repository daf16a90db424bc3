"""Who runs the jobs: one interface, two ways. :class:`LocalPool` (worker
processes on this machine, spawned) and :class:`RayPool` (Ray actors on a
cluster, or a local Ray) both drive the same :class:`~.worker.Worker` with
the same jobs; ``results(jobs)`` yields ``(index, rows, stats)`` as jobs finish."""
from __future__ import annotations

import multiprocessing
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from ..errors import ToonshadeError
from .worker import Job, Worker, usable_cores, worker_threads


class ExecutorError(ToonshadeError, RuntimeError):
    """The executor cannot start (Ray not installed, no cluster at the address)."""


class Executor:
    """Runs :class:`Job` s on :class:`Worker` s; a context manager."""

    workers: int = 1

    def results(self, jobs: list[Job]):                  # pragma: no cover - abstract
        raise NotImplementedError

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @staticmethod
    def failed(job: Job, error: str):
        """The rows of a job whose worker died."""
        return job.index, [dict(f.row, error=error, files={}, seconds=0.0) for f in job.frames], {}


class _Deaths:
    """What an executor does when its workers die, whatever runs them: the
    jobs that were in flight are suspects, run again one at a time; a job
    that kills a worker alone is a failed row; ``give_up`` of those in a row
    fail the rest at once. ``who``/``whom``: the worker in the messages,
    singular and plural."""

    def __init__(self, give_up: int, who: str, whom: str):
        self.give_up, self.who, self.whom = give_up, who, whom
        self.suspects: list[Job] = []          # popped from the end: the lowest index first
        self.in_a_row = 0

    def suspect(self, job: Job) -> None:
        self.suspects.append(job)
        self.suspects.sort(key=lambda j: j.index, reverse=True)

    def killed(self, job: Job):
        """The row of a job that killed its worker alone."""
        self.in_a_row += 1
        return Executor.failed(job, f"{self.who} died (crashed or killed) while drawing this model")

    def survived(self) -> None:
        self.in_a_row = 0

    @property
    def gave_up(self) -> bool:
        return self.in_a_row >= self.give_up

    def rest(self, jobs):
        """The rows of the jobs not drawn once it gave up."""
        for job in jobs:
            yield Executor.failed(job, f"not drawn: {self.whom} died on {self.in_a_row} models in a row")


# -- local processes ---------------------------------------------------------

_WORKER: Worker | None = None


def _init_local(threads: str) -> None:
    global _WORKER
    _WORKER = Worker(threads)


def _run_local(job: Job):
    return _WORKER.run(job)


class LocalPool(Executor):
    """``workers`` spawned processes (None: the cores this process may use), one
    Worker (one GL context) each. ``workers=0`` runs in this process (no pool:
    for debugging).

    A worker that dies (a crash in a driver, the OOM killer) takes the pool
    with it, and every job in flight then fails with it, the one that killed
    it among them. Those jobs are run again in a new pool one at a time: a job
    that kills its worker alone is the one, a failed row; the others draw as
    usual, and so does the rest of the batch. Up to :attr:`IN_FLIGHT` jobs a
    worker are handed out at once, so few are in flight when that happens.
    Workers that die :attr:`GIVE_UP` times in a row, each on its own job (no
    GL in the worker processes, say), fail the rest of the batch at once."""

    IN_FLIGHT = 2
    GIVE_UP = 3
    #: what a pool process runs for a job (a module-level function: it is sent by name)
    target = staticmethod(_run_local)

    def __init__(self, workers: int | None = None):
        self.workers = usable_cores() if workers is None else int(workers)
        self._pool = None
        self._inline = None

    def _start(self) -> None:
        self._pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"),
                                         initializer=_init_local, initargs=(worker_threads(self.workers),))

    def _stop(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def results(self, jobs):
        if self.workers == 0:
            if self._inline is None:
                self._inline = Worker(worker_threads(1))
            for job in jobs:
                yield self._inline.run(job)
            return
        queue = list(jobs)[::-1]                          # pop() hands them out in the order given
        deaths = _Deaths(self.GIVE_UP, "worker process", "worker processes")
        suspects = deaths.suspects
        while queue or suspects:
            if deaths.gave_up:
                yield from deaths.rest(suspects[::-1] + queue[::-1])
                break
            if self._pool is None:
                self._start()
            alone = bool(suspects)
            source, limit = (suspects, 1) if alone else (queue, self.IN_FLIGHT * self.workers)
            running: dict = {}
            broken = False
            while (source or running) and not broken:
                while source and len(running) < limit:
                    job = source.pop()
                    running[self._pool.submit(self.target, job)] = job
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for fut in done:
                    job = running.pop(fut)
                    try:
                        result = fut.result()
                    except BrokenProcessPool:
                        broken = True
                        if alone:                          # it alone killed a worker: it is the one
                            yield deaths.killed(job)
                        else:
                            deaths.suspect(job)
                        continue
                    except Exception as exc:               # a job that could not even be sent or read back
                        result = self.failed(job, f"worker: {type(exc).__name__}: {exc}")
                    deaths.survived()
                    yield result
            if broken:                                     # the rest in flight went down with it
                self._stop()
                for fut, job in running.items():
                    if fut.done() and not fut.cancelled() and fut.exception() is None:
                        yield fut.result()
                    else:
                        deaths.suspect(job)
        self._stop()

    def close(self):
        self._stop()
        if self._inline is not None:
            self._inline.close()
            self._inline = None


# -- Ray ----------------------------------------------------------------------

class _RayWorker:
    """A Ray actor holding one Worker; on a GPU it uses that GPU's EGL device.
    llvmpipe gets the CPUs Ray gave the actor (``threads`` None: one CPU, so
    LP_NUM_THREADS=0, as a pool worker with a core of its own)."""

    def __init__(self, threads: str | None = None):
        gl = None
        cpus = 1
        try:
            import ray
            ids = ray.get_gpu_ids()
            if ids:
                gl = f"egl:{int(ids[0])}"
            cpus = int(ray.get_runtime_context().get_assigned_resources().get("CPU", 1)) or 1
        except Exception:
            pass
        self.worker = Worker(threads if threads is not None else worker_threads(1, cpus), gl=gl)

    def run(self, job):
        return self.worker.run(job)


class RayPool(Executor):
    """``workers`` Ray actors (each ``num_cpus=1``, ``num_gpus=gpus_per_worker``).
    ``address``: 'auto' or None starts a local Ray (``num_cpus`` = the cores,
    unless Ray is already initialised); else the address of a running
    cluster (``ray start --head`` prints it). Output paths must be on a file
    system every node sees. Each actor has up to :attr:`IN_FLIGHT` jobs
    queued, so it never waits for the driver between two models. An actor
    that dies is replaced, and its jobs run again one at a time, as
    :class:`LocalPool` does with a dead worker process."""

    IN_FLIGHT = 2
    GIVE_UP = LocalPool.GIVE_UP
    #: the actor's class (tests put one in that dies on purpose)
    actor_class = _RayWorker

    def __init__(self, workers: int | None = None, address: str | None = "auto", gpus_per_worker: float = 0.0,
                 num_cpus: int | None = None):
        try:
            import ray
        except ImportError:
            raise ExecutorError("--ray needs Ray: pip install 'toonshade[ray]'") from None
        self.ray = ray
        self._started = False
        if not ray.is_initialized():
            kwargs = dict(include_dashboard=False, logging_level="ERROR", log_to_driver=False,
                          configure_logging=True)
            try:
                if address in (None, "auto", "local"):
                    ray.init(num_cpus=num_cpus or usable_cores(), **kwargs)
                else:
                    ray.init(address=address, **kwargs)
            except Exception as exc:
                raise ExecutorError(f"Ray at {address!r}: {type(exc).__name__}: {exc}") from None
            self._started = True
        cpus = int(ray.available_resources().get("CPU", 1)) or 1
        self.workers = max(1, cpus if workers is None else int(workers))
        self.gpus = float(gpus_per_worker or 0)
        self._actor = ray.remote(num_cpus=1, num_gpus=self.gpus)(self.actor_class)
        self._actors = [self._actor.remote() for _ in range(self.workers)]

    def results(self, jobs):
        ray = self.ray
        from ray.exceptions import RayActorError
        queue = list(jobs)[::-1]                          # pop() hands them out in the order given
        deaths = _Deaths(self.GIVE_UP, "Ray actor", "Ray actors")
        suspects = deaths.suspects
        running = {}
        free = [a for _ in range(self.IN_FLIGHT) for a in self._actors]    # each actor's first job, then its second
        free.reverse()
        while queue or suspects or running:
            if deaths.gave_up:
                yield from deaths.rest([v[0] for v in running.values()] + suspects[::-1] + queue[::-1])
                return
            alone = bool(suspects)
            while free and (suspects if alone else queue) and (not alone or not running):
                job = (suspects if alone else queue).pop()
                actor = free.pop()
                running[actor.run.remote(job)] = (job, actor, alone)
            done, _ = ray.wait(list(running), num_returns=1)
            for ref in done:
                job, actor, was_alone = running.pop(ref)
                try:
                    result = ray.get(ref)
                except RayActorError:                     # the actor died: a new one in its place
                    self._replace(actor, free)
                    if was_alone:
                        yield deaths.killed(job)
                    else:
                        deaths.suspect(job)
                    continue
                except Exception as exc:
                    result = self.failed(job, f"Ray worker: {type(exc).__name__}: {str(exc).splitlines()[0]}")
                free.append(actor)
                deaths.survived()
                yield result

    def _replace(self, dead, free: list) -> None:
        """A new actor for ``dead`` (once: its other queued job fails too), which
        loses its places in ``free``."""
        free[:] = [a for a in free if a is not dead]
        if not any(a is dead for a in self._actors):
            return
        try:
            self.ray.kill(dead)
        except Exception:
            pass
        new = self._actor.remote()
        self._actors = [new if a is dead else a for a in self._actors]
        free.extend([new] * self.IN_FLIGHT)

    def close(self):
        for a in getattr(self, "_actors", []):
            try:
                self.ray.kill(a)
            except Exception:
                pass
        self._actors = []
        if self._started:
            self.ray.shutdown()
            self._started = False


def make_executor(workers: int | None = None, ray: str | None = None, gpus_per_worker: float = 0.0) -> Executor:
    """The local pool, or Ray when ``ray`` is an address or 'auto'."""
    if ray is not None:
        return RayPool(workers, ray, gpus_per_worker)
    if gpus_per_worker:
        raise ExecutorError("--gpus-per-worker applies to Ray actors (--ray)")
    return LocalPool(workers)
