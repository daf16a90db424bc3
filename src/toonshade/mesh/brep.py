"""STEP and IGES: CAD's exact surfaces (B-rep), tessellated by OpenCASCADE
through cascadio into a GLB that the glTF reader then reads with its limits.

cascadio is the ``cad`` extra (``pip install 'toonshade[cad]'``); without it
a STEP or IGES file is one line saying so. The tessellation follows the
part's size: a chord error of :data:`CHORD_SHARE` of its bounding box's
diagonal (relative to each edge), so a watch screw and a car body come out
alike, and :data:`ANGLE_DEG` degrees between neighbouring facets at most.
STEP keeps its coordinates (and its units, in metres) in the GLB; IGES comes
out in OpenCASCADE's own unit, millimetres, whatever the file's, and is
scaled to metres here (:data:`IGES_TO_METRES`). No axis is stated, CAD's
habit is Z up (:data:`toonshade.mesh.orient.HABIT_UP`). OpenCASCADE's
messages (it prints to the process's standard output, where a PNG may be
going) are silenced while it reads.
"""
from __future__ import annotations

import math
import os
import sys
from contextlib import contextmanager

from .errors import ModelError
from .mesh import Mesh

#: the extra that reads these formats, as the error says it
INSTALL_HINT = "pip install 'toonshade[cad]'"
#: relative chord error of the tessellation (cascadio's tol_linear with tol_relative)
CHORD_SHARE = 0.01
#: the largest angle between neighbouring facets of a curved face
ANGLE_DEG = 20.0
#: OpenCASCADE's IGES reader gives millimetres, whatever unit the file is in
IGES_TO_METRES = 0.001


@contextmanager
def _quiet_stdout():
    """File descriptor 1 pointed at the null device (C++ code writes there itself)."""
    try:
        sys.stdout.flush()
    except (AttributeError, OSError, ValueError):
        pass
    try:
        saved = os.dup(1)
    except OSError:                          # no standard output at all: nothing to protect
        yield
        return
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(null)


def read_brep(data: bytes, format: str, name: str) -> Mesh:
    """Read the bytes of a STEP (``format`` "step") or IGES ("iges") file called ``name``."""
    try:
        import cascadio
    except ImportError:
        raise ModelError(name, None, f"reading {format.upper()} needs cascadio (OpenCASCADE): {INSTALL_HINT}") from None
    kind = cascadio.FileType.STEP if format == "step" else cascadio.FileType.IGES
    try:
        with _quiet_stdout():
            glb = cascadio.to_glb_bytes(bytes(data), kind, tol_linear=CHORD_SHARE, tol_angular=math.radians(ANGLE_DEG),
                                        tol_relative=True, merge_primitives=True, use_parallel=False)
    except Exception as exc:                 # noqa: BLE001 - OpenCASCADE's own failure is the file's problem
        raise ModelError(name, format.upper(), f"cannot be read ({type(exc).__name__}: {exc})") from None
    if not glb:
        raise ModelError(name, format.upper(), "OpenCASCADE read no shape from it (not a valid file, or no solids)")
    from .trimesh_io import read_trimesh
    try:
        mesh = read_trimesh(glb, "glb", name, None)
    except ModelError as exc:
        if "no triangle" in exc.detail or "no meshes" in exc.detail:
            raise ModelError(name, format.upper(), "no surfaces to draw (the file holds no solids or faces)") from None
        raise
    if format == "iges":
        mesh.positions = (mesh.positions * IGES_TO_METRES).astype(mesh.positions.dtype)
    mesh.source_format = format
    return mesh
