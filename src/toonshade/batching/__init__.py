"""Collections at scale: ``toonshade.batch(...)`` / ``toonshade batch``.

:mod:`.sources` (what to draw), :mod:`.run` (the plan, resume, the manifest),
:mod:`.executor` (a local process pool or Ray actors, one interface),
:mod:`.worker` (one Renderer per worker, a model loaded once for all its
images), :mod:`.aov` (depth, normal, mask)."""
from .executor import Executor, ExecutorError, LocalPool, RayPool, make_executor
from .run import MANIFEST, BatchError, batch, summary
from .sources import SourceError

__all__ = ["MANIFEST", "BatchError", "Executor", "ExecutorError", "LocalPool", "RayPool", "SourceError", "batch",
           "make_executor", "summary"]
