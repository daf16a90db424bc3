"""The indexed triangle mesh every loader produces and every renderer draws."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class Material:
    """A material as the file gives it.

    ``color`` is the diffuse colour (RGB, 0..1); ``texture`` is an optional
    base-colour image as an (H, W, 4) uint8 array; ``extras`` keeps every other
    field of the file (three.js ``DbgName``, ``colorSpecular``, ...).
    """

    name: str = ""
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    texture: np.ndarray | None = None
    extras: dict[str, Any] = field(default_factory=dict)


#: meshes with more used vertices than this frame and scissor by their convex hull's
HULL_MIN_POINTS = 4096
#: how many times :meth:`Mesh.hull_points` hands out every used vertex before it
#: computes the hull: about as many uses of every point as qhull costs (measured on
#: meshes of 12k-50k vertices, importing SciPy on top: docs/benchmarks.md).
#: A frame asks once or twice: a still, or a batch's 4 views in one style, never
#: pays for a hull; a turntable or the studio buys it within its first frames.
HULL_RENT = 12


@dataclass(eq=False)
class Mesh:
    """An indexed triangle mesh whose every attribute is per vertex.

    Vertices are split wherever face corners differ in any attribute, so
    ``positions[indices]`` gives each triangle's corners and
    ``normals[indices]`` their normals.
    """

    positions: np.ndarray                      # (V, 3) float32
    indices: np.ndarray                        # (F, 3) uint32
    normals: np.ndarray | None = None          # (V, 3) float32
    uv_layers: list[np.ndarray] = field(default_factory=list)   # each (V, 2) float32
    colors: np.ndarray | None = None           # (V, 3) float32 in 0..1
    material_ids: np.ndarray | None = None     # (F,) int32
    materials: list[Material] = field(default_factory=list)
    name: str = ""
    source_format: str = ""
    extras: dict[str, Any] = field(default_factory=dict)   # morphTargets, bones, skin...
    #: False when the file gave no normals and the reader made flat ones
    #: (``load(normals="auto")`` then builds smooth normals split at creases)
    normals_from_file: bool = True
    #: the up axis ``load`` turned to +Y and why (a :class:`~toonshade.mesh.orient.UpAxis`; None: not loaded)
    up: Any = None
    #: whether ``load`` turned it half round to face the camera, and why (a :class:`~toonshade.mesh.orient.Front`)
    front: Any = None
    #: the mesh this one is a pose of (:mod:`toonshade.motion`): the same vertices in the same
    #: order and the same index array, moved; the line engine reuses its welding and edge table
    rest: Mesh | None = None

    def __post_init__(self) -> None:
        self.positions = np.ascontiguousarray(self.positions, dtype=np.float32).reshape(-1, 3)
        self.indices = np.ascontiguousarray(self.indices, dtype=np.uint32).reshape(-1, 3)
        if self.normals is not None:
            self.normals = np.ascontiguousarray(self.normals, dtype=np.float32).reshape(-1, 3)
        self.uv_layers = [np.ascontiguousarray(u, dtype=np.float32).reshape(-1, 2) for u in self.uv_layers]
        if self.colors is not None:
            self.colors = np.ascontiguousarray(self.colors, dtype=np.float32).reshape(-1, 3)
        if self.material_ids is None:
            self.material_ids = np.zeros(len(self.indices), dtype=np.int32)
        else:
            self.material_ids = np.ascontiguousarray(self.material_ids, dtype=np.int32).reshape(-1)

    # -- sizes -------------------------------------------------------------
    @property
    def vertex_count(self) -> int:
        return int(self.positions.shape[0])

    @property
    def triangle_count(self) -> int:
        return int(self.indices.shape[0])

    @property
    def uvs(self) -> np.ndarray | None:
        """The first UV layer, or None."""
        return self.uv_layers[0] if self.uv_layers else None

    # -- geometry ------------------------------------------------------------
    def _geometry_key(self) -> tuple:
        # Like the GPU buffer cache: replacing an array is noticed, editing
        # one in place is not (assign a new array after changing geometry).
        return (id(self.positions), self.positions.shape, id(self.indices), self.indices.shape)

    def bounds(self) -> np.ndarray:
        """(2, 3) array: minimum and maximum corner of the axis-aligned box
        of the vertices that triangles use. Computed once per geometry."""
        return self._bounds_and_sphere()[0].copy()

    def bounding_sphere(self) -> tuple[np.ndarray, float]:
        """Centre and radius of a sphere enclosing every vertex (box centre).
        Computed once per geometry: cameras ask for it every frame."""
        _, centre, radius = self._bounds_and_sphere()
        return centre.copy(), radius

    def _bounds_and_sphere(self) -> tuple[np.ndarray, np.ndarray, float]:
        key = self._geometry_key()
        cached = self.__dict__.get("_bounds_cache")
        if cached is not None and cached[0] == key:
            return cached[1]
        if self.vertex_count == 0:
            box = np.zeros((2, 3), dtype=np.float32)
            value = (box, box[0].copy(), 1.0)
        else:
            used = self._used_positions()
            cols = [used[:, k] for k in range(3)]              # by columns: a reduction across rows strides
            box = np.array([[c.min() for c in cols], [c.max() for c in cols]], dtype=used.dtype)
            centre = (box[0] + box[1]) / 2.0

            def farthest(p) -> float:
                d = [p[:, k] - centre[k] for k in range(3)]
                return float(np.sqrt((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).max()))
            with np.errstate(over="ignore"):
                radius = farthest(self.positions)
            if not np.isfinite(radius):            # float32 squares overflow past 1.8e19: again in float64
                radius = farthest(self.positions.astype(np.float64))
            value = (box, centre, radius if radius > 0 else 1.0)
        self.__dict__["_bounds_cache"] = (key, value)
        return value

    def _used_positions(self) -> np.ndarray:
        """The positions the triangles use (all of them without triangles):
        a mask rather than a sort of the indices (a tenth of the time)."""
        if not self.triangle_count:
            return self.positions
        used = np.zeros(len(self.positions), dtype=bool)
        used[self.indices.reshape(-1)] = True
        return self.positions if used.all() else self.positions[used]

    def hull_points(self) -> np.ndarray:
        """Points whose projected bounds are the model's from any view (their
        box is the whole model's under any perspective): the used vertices,
        or the vertices of their convex hull. The hull is computed for meshes
        of over :data:`HULL_MIN_POINTS` used vertices once they have been
        asked for :data:`HULL_RENT` times, "renting" until then (a still never
        pays for it); the bounds and fit cameras are the same either way (the
        extremes are hull vertices, computed from the same numbers). Flat
        meshes keep every vertex (qhull refuses them). Cached per geometry."""
        key = self._geometry_key()
        cached = self.__dict__.get("_hull_cache")
        if cached is not None and cached[0] == key and cached[2] is None:
            return cached[1]
        if cached is not None and cached[0] == key:
            points, asks = cached[1], cached[2] + 1
        else:
            used = self._used_positions()
            points, asks = (np.asarray(used, dtype=np.float64) if len(used) else np.zeros((1, 3))), 1
        if len(points) <= HULL_MIN_POINTS:
            asks = None                                   # small: every vertex, for good
        elif asks > HULL_RENT:
            try:
                from scipy.spatial import ConvexHull
                points = points[ConvexHull(points).vertices]
            except Exception:          # flat or degenerate (qhull refuses): every point counts
                pass
            asks = None
        self.__dict__["_hull_cache"] = (key, points, asks)
        return points

    def face_normals(self) -> np.ndarray:
        """(F, 3) unit normals of the triangles (counter-clockwise = front)."""
        from .normals import face_normals
        return face_normals(self.positions, self.indices)

    def attributes(self) -> list[str]:
        """Names of the attributes present, for `toonshade info`."""
        names = ["position"]
        if self.normals is not None:
            names.append("normal")
        names += [f"uv{i}" if i else "uv" for i in range(len(self.uv_layers))]
        if self.colors is not None:
            names.append("color")
        if len(self.materials) > 1 or (self.material_ids is not None and self.material_ids.any()):
            names.append("material_id")
        return names

    def _repr_html_(self) -> str | None:
        """Jupyter: a summary table and a small ``cel`` thumbnail (never raises)."""
        try:
            from ..notebook.summary import mesh_html
            return mesh_html(self)
        except Exception:       # noqa: BLE001 - a repr must never fail; Jupyter falls back to text
            return None

    def __repr__(self) -> str:
        return (f"Mesh(name={self.name!r}, format={self.source_format!r}, "
                f"vertices={self.vertex_count}, triangles={self.triangle_count}, "
                f"attributes={self.attributes()})")
