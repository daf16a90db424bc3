"""A glTF's clips played: the file's skins, morph targets and node animation posed at any time.

:func:`load_animation` reads a glTF / GLB into an :class:`Animation`; its
:meth:`~Animation.mesh_at` is the model at a time of a clip, a
:class:`~toonshade.mesh.Mesh` every renderer, style and line engine draws. The
posed meshes of one animation share their layout (the same vertices in the
same order, the same index array), so the line engine reuses the rest pose's
welding and edge table and finds only the features anew each frame.

Posing follows the glTF 2.0 specification, as three.js and Blender play it:

* a channel samples its keys STEP, LINEAR (rotations by spherical
  interpolation, the shorter way) or CUBICSPLINE (Hermite, with the keys'
  tangents scaled by the key interval; rotations normalised after);
  before the first key it holds the first, after the last the last;
* a node's local matrix is T R S (or the file's matrix), its world matrix
  its parent's times its own;
* morph targets add their weighted displacements to the positions and
  normals first; a skinned vertex then moves by its joints' world matrices
  times their inverse bind matrices, blended by its weights (any number of
  influences: every JOINTS_n / WEIGHTS_n set), and the skinned mesh's own
  node transform is ignored, as the spec says; other meshes move with
  their node;
* normals go through the inverse transpose of the blended matrix (its
  cofactors), so a non-uniform scale keeps them perpendicular.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ToonshadeError
from .mesh.errors import ModelError
from .mesh.gltf_rig import Clip, Rig, read_rig
from .mesh.mesh import Material, Mesh


#: the most poses the clip's box is worked out from (its frames, or this many evenly spread over
#: a longer clip): what framing a clip costs stays bounded whatever its length
BOUNDS_POSES = 240


class ClipError(ToonshadeError, ValueError):
    """A clip asked for that the file does not have, or bad timing arguments."""


# -- sampling -------------------------------------------------------------------------

def _slerp(a: np.ndarray, b: np.ndarray, s: float) -> np.ndarray:
    d = float(np.dot(a, b))
    if d < 0.0:                                          # the shorter way round
        b, d = -b, -d
    if d > 0.9995:
        q = a + s * (b - a)
    else:
        theta = math.acos(min(d, 1.0))
        q = (math.sin((1.0 - s) * theta) * a + math.sin(s * theta) * b) / math.sin(theta)
    n = np.linalg.norm(q)
    return q / n if n > 0 else a


def sample(channel, t: float) -> np.ndarray:
    """The value of ``channel`` (a :class:`~toonshade.mesh.gltf_rig.Channel`) at time ``t``."""
    times, values, how = channel.times, channel.values, channel.interpolation
    cubic = how == "CUBICSPLINE"
    if t <= times[0] or len(times) == 1:
        return values[0, 1] if cubic else values[0]
    if t >= times[-1]:
        return values[-1, 1] if cubic else values[-1]
    i = int(np.searchsorted(times, t, side="right")) - 1
    t0, t1 = float(times[i]), float(times[i + 1])
    s = (t - t0) / (t1 - t0)
    rotation = channel.path == "rotation"
    if how == "STEP":
        return values[i]
    if how == "LINEAR":
        if rotation:
            return _slerp(values[i], values[i + 1], s)
        return values[i] + s * (values[i + 1] - values[i])
    dt = t1 - t0
    s2, s3 = s * s, s * s * s
    v = ((2 * s3 - 3 * s2 + 1) * values[i, 1] + (s3 - 2 * s2 + s) * dt * values[i, 2]
         + (-2 * s3 + 3 * s2) * values[i + 1, 1] + (s3 - s2) * dt * values[i + 1, 0])
    if rotation:
        n = np.linalg.norm(v)
        v = v / n if n > 0 else values[i, 1]
    return v


# -- transforms -------------------------------------------------------------------------

def trs_matrices(t: np.ndarray, r: np.ndarray, s: np.ndarray) -> np.ndarray:
    """(N, 4, 4) matrices T R S of translations (N, 3), unit quaternions x y z w (N, 4) and scales (N, 3)."""
    n = len(t)
    q = r / np.maximum(np.linalg.norm(r, axis=1, keepdims=True), 1e-300)
    x, y, z, w = q.T
    m = np.zeros((n, 4, 4))
    m[:, 0, 0] = 1 - 2 * (y * y + z * z)
    m[:, 0, 1] = 2 * (x * y - z * w)
    m[:, 0, 2] = 2 * (x * z + y * w)
    m[:, 1, 0] = 2 * (x * y + z * w)
    m[:, 1, 1] = 1 - 2 * (x * x + z * z)
    m[:, 1, 2] = 2 * (y * z - x * w)
    m[:, 2, 0] = 2 * (x * z - y * w)
    m[:, 2, 1] = 2 * (y * z + x * w)
    m[:, 2, 2] = 1 - 2 * (x * x + y * y)
    m[:, :3, :3] *= s[:, None, :]
    m[:, :3, 3] = t
    m[:, 3, 3] = 1.0
    return m


def _apply(m, p: np.ndarray, n: np.ndarray | None):
    """Points ``p`` (3, V) through 3x4 matrices ``m`` (12 rows, row-major: each an array of V
    or a number) and normals ``n`` (3, V) through their inverse transposes, up to length: the
    cofactor matrix (columns c1 x c2, c2 x c0, c0 x c1 of the columns c), signed by the
    determinant. Component rows throughout: every operation runs along contiguous memory."""
    rows = [[m[4 * r + c] for c in range(4)] for r in range(3)]
    out = np.stack([rows[r][0] * p[0] + rows[r][1] * p[1] + rows[r][2] * p[2] + rows[r][3] for r in range(3)])
    if n is None:
        return out, None
    col = [[rows[r][c] for r in range(3)] for c in range(3)]

    def cross(u, v):
        return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])

    c0, c1, c2 = cross(col[1], col[2]), cross(col[2], col[0]), cross(col[0], col[1])
    det = col[0][0] * c0[0] + col[0][1] * c0[1] + col[0][2] * c0[2]
    sign = np.where(np.asarray(det) < 0, -1.0, 1.0)
    nn = np.stack([(c0[r] * n[0] + c1[r] * n[1] + c2[r] * n[2]) * sign for r in range(3)])
    return out, nn


@dataclass
class Pose:
    world: np.ndarray                  # (N, 4, 4) every node's world matrix
    weights: dict                      # node -> its morph weights, where animated


class Animation:
    """A glTF's model and its clips; :meth:`mesh_at` poses it (see the module)."""

    def __init__(self, rig: Rig, name: str = ""):
        self.rig = rig
        self.name = name or rig.name
        if not rig.parts:
            raise ModelError(self.name, None, "has no triangles to draw")
        for p in rig.parts:                                      # influence rows, contiguous (see _posed)
            if p.joints is not None:
                p.joints_t = np.ascontiguousarray(p.joints.T, np.intp)
                p.weights_t = np.ascontiguousarray(p.weights.T, np.float32)
        starts = np.cumsum([0] + [len(p.positions) for p in rig.parts])
        self._starts = starts
        self._depth_levels = self._levels()
        nodes = rig.nodes                  # the file's own transforms, once: a pose copies and animates them
        self._trs = (np.array([n.translation for n in nodes]).reshape(-1, 3),
                     np.array([n.rotation for n in nodes]).reshape(-1, 4), np.array([n.scale for n in nodes]).reshape(-1, 3))
        self._matrix_nodes = np.array([i for i, n in enumerate(nodes) if n.matrix is not None], np.int64)
        self._matrices = np.array([nodes[i].matrix for i in self._matrix_nodes]).reshape(-1, 4, 4)
        indices = np.concatenate([p.indices + s for p, s in zip(rig.parts, starts[:-1])]).astype(np.uint32)
        self._has_normals = all(p.normals is not None for p in rig.parts)
        uv = None
        if any(p.uv is not None for p in rig.parts):
            uv = np.concatenate([p.uv if p.uv is not None else np.zeros((len(p.positions), 2))
                                 for p in rig.parts]).astype(np.float32)
        material_ids = np.concatenate([np.full(len(p.indices), p.material, np.int32) for p in rig.parts])
        used = np.unique(material_ids)
        remap = np.zeros(len(rig.materials), np.int32)
        remap[used] = np.arange(len(used), dtype=np.int32)
        self._materials = [Material(*rig.materials[k]) for k in used]
        self._indices, self._uv, self._material_ids = indices, uv, remap[material_ids]
        with np.errstate(over="ignore", invalid="ignore"):
            rest = self._posed(self._pose(None, 0.0))
        self.rest = self._mesh(*rest, rest=None)

    # -- clips
    @property
    def clips(self) -> list[str]:
        return [c.name for c in self.rig.clips]

    def clip(self, name: str | int | None = None) -> Clip:
        """The clip called ``name`` (or its number); the file's first when None."""
        clips = self.rig.clips
        if not clips:
            raise ClipError(f"{self.name}: has no animation clips (nothing moves)")
        if name is None:
            return clips[0]
        for k, c in enumerate(clips):
            if c.name == name or str(k) == str(name):
                return c
        raise ClipError(f"{self.name}: no clip {name!r} (the file has: {', '.join(repr(c) for c in self.clips)})")

    def times(self, clip: str | int | None = None, fps: float = 30.0, loop: bool = False) -> np.ndarray:
        """The frame times of a clip at ``fps``: its first key to its last, the last frame
        left out when ``loop`` (it would be the first again)."""
        c = self.clip(clip)
        fps = float(fps)
        if not (math.isfinite(fps) and fps > 0):
            raise ClipError(f"fps must be a positive number, not {fps}")
        from .animation import MAX_FRAMES
        length = c.duration - c.start
        n = int(math.floor(length * fps + 1e-9)) + (0 if loop else 1)
        n = max(n, 1)
        if n > MAX_FRAMES:
            raise ClipError(f"{self.name}: clip {c.name!r} of {length:g} s is {n:,} frames at {fps:g} fps, "
                            f"more than the limit of {MAX_FRAMES:,}")
        return c.start + np.arange(n) / fps

    # -- the file's cameras
    @property
    def cameras(self) -> list[str]:
        """The names of the cameras the file places in its scene (``camera=NAME`` draws through one)."""
        return [c.name for c in self.rig.cameras]

    def camera_at(self, name: str, t: float = 0.0, clip: str | int | None = None):
        """The file's camera ``name`` as a :class:`~toonshade.camera.Camera` at time ``t`` of
        ``clip`` (a camera on an animated node follows it; ``clip=False``: the file's rest
        pose, no clip played): it looks down its node's -Z with
        the node's +Y up, the file's vertical field of view and near plane; far, where the
        file leaves it infinite, past the clip's box."""
        from .camera import Camera
        cam = next((c for c in self.rig.cameras if c.name == name), None)
        if cam is None:
            have = ", ".join(repr(n) for n in self.cameras) or "none"
            raise ClipError(f"{self.name}: no camera {name!r} in the file (it has: {have})")
        if cam.kind != "perspective":
            raise ClipError(f"{self.name}: camera {name!r} is orthographic, which toonshade does not draw yet")
        c = None if clip is False or not self.rig.clips else self.clip(clip)
        m = self._pose(c, float(t)).world[cam.node]
        eye = m[:3, 3]
        forward = m[:3, :3] @ np.array([0.0, 0.0, -1.0])
        up = m[:3, :3] @ np.array([0.0, 1.0, 0.0])
        if not (np.linalg.norm(forward) > 0 and np.linalg.norm(up) > 0 and np.isfinite(m).all()):
            raise ClipError(f"{self.name}: camera {name!r} has no direction at {t:g} s (its node is scaled to 0)")
        forward, up = forward / np.linalg.norm(forward), up / np.linalg.norm(up)
        far = cam.zfar
        if far is None:
            lo, hi = self.bounds(c.name) if c is not None else self.rest.bounds()
            far = max(float(np.linalg.norm(np.maximum(np.abs(lo - eye), np.abs(hi - eye)))) * 2.0, cam.znear * 10.0)
        return Camera(position=tuple(eye), target=tuple(eye + forward), up=tuple(up),
                      fov=math.degrees(cam.yfov), near=cam.znear, far=far)

    # -- posing
    def _levels(self) -> list[np.ndarray]:
        """The scene's nodes by depth (roots first): a level's world matrices are one product."""
        parent, depth = self.rig.parent, {}
        for i in self.rig.order:
            depth[i] = 0 if parent[i] < 0 else depth[int(parent[i])] + 1
        levels: dict[int, list[int]] = {}
        for i, d in depth.items():
            levels.setdefault(d, []).append(i)
        return [np.asarray(levels[d], np.int64) for d in sorted(levels)]

    def _pose(self, clip: Clip | None, t: float) -> Pose:
        tr, ro, sc = (a.copy() for a in self._trs)
        weights = {}
        for ch in (clip.channels if clip is not None else ()):
            v = sample(ch, t)
            if ch.path == "translation":
                tr[ch.node] = v
            elif ch.path == "rotation":
                ro[ch.node] = v
            elif ch.path == "scale":
                sc[ch.node] = v
            else:
                weights[ch.node] = v
        local = trs_matrices(tr, ro, sc)
        if len(self._matrix_nodes):
            local[self._matrix_nodes] = self._matrices
        world = local.copy()
        parent = self.rig.parent
        for level in self._depth_levels[1:]:
            world[level] = world[parent[level]] @ local[level]
        return Pose(world, weights)

    def _posed(self, pose: Pose) -> tuple[np.ndarray, np.ndarray]:
        rig = self.rig
        total = int(self._starts[-1])
        positions = np.empty((3, total))                       # component rows (see _apply)
        normals = np.empty((3, total)) if self._has_normals else None
        for part, s in zip(rig.parts, self._starts[:-1]):
            p, n = part.positions.T, None if part.normals is None else part.normals.T
            if part.targets:
                node = rig.nodes[part.node]
                w = pose.weights.get(part.node)
                if w is None:
                    w = node.weights if node.weights is not None else rig.mesh_weights[part.mesh]
                if np.any(w):
                    p = p + sum(wk * d.T for wk, (d, _) in zip(w, part.targets) if wk)
                    if n is not None:
                        n = n + sum(wk * dn.T for wk, (_, dn) in zip(w, part.targets) if wk and dn is not None)
            skin = rig.nodes[part.node].skin
            if part.joints is not None and skin is not None:
                sk = rig.skins[skin]
                joint = np.ascontiguousarray((pose.world[sk.joints] @ sk.inverse_bind)[:, :3, :].reshape(-1, 12).T,
                                             np.float32)          # (float32 as a GPU skins: half the memory)
                m = np.zeros((12, len(part.positions)), np.float32)
                for k in range(part.joints.shape[1]):                # influence by influence
                    m += part.weights_t[k] * joint.take(part.joints_t[k], axis=1)
            else:
                m = pose.world[part.node][:3, :].reshape(-1)
            out, nn = _apply(m, p, n)
            positions[:, s:s + out.shape[1]] = out
            if normals is not None:
                normals[:, s:s + out.shape[1]] = nn
        positions = positions.T
        if normals is None:
            from .mesh.normals import smooth_normals
            corner = smooth_normals(positions, self._indices)
            normals = np.zeros((total, 3))
            normals[self._indices.reshape(-1)] = corner.reshape(-1, 3)
        else:
            normals = normals.T
        length = np.sqrt(np.einsum("ij,ij->i", normals, normals))[:, None]
        normals = np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)
        return positions, normals

    def _mesh(self, positions, normals, rest: Mesh | None) -> Mesh:
        from .mesh.orient import Front, UpAxis
        if not np.isfinite(positions).all():
            raise ModelError(self.name, None, "a pose moves vertices to infinity or NaN")
        mesh = Mesh(positions=positions.astype(np.float32), indices=self._indices,
                    normals=normals.astype(np.float32), uv_layers=[] if self._uv is None else [self._uv],
                    material_ids=self._material_ids, materials=self._materials, name=self.name,
                    source_format="gltf", normals_from_file=self._has_normals, rest=rest)
        mesh.up, mesh.front = UpAxis("y", "glTF states Y", "y"), Front(False, "a clip plays as the file sets it")
        return mesh

    def mesh_at(self, t: float, clip: str | int | None = None) -> Mesh:
        """The model at time ``t`` (seconds) of ``clip`` (the first when None)."""
        t = float(t)
        if not math.isfinite(t):
            raise ClipError(f"a time must be finite, not {t}")
        with np.errstate(over="ignore", invalid="ignore"):          # (a pose off to infinity is refused whole)
            posed = self._posed(self._pose(self.clip(clip), t))
        return self._mesh(*posed, rest=self.rest)

    def meshes(self, clip: str | int | None = None, fps: float = 30.0, loop: bool = False):
        """The posed meshes of a clip's frames, one at a time."""
        c = self.clip(clip)
        return (self.mesh_at(t, c.name) for t in self.times(c.name, fps, loop))

    def bounds(self, clip: str | int | None = None, fps: float = 30.0) -> np.ndarray:
        """(2, 3): the box every frame of the clip lies in (its fit camera frames all of it;
        from :data:`BOUNDS_POSES` poses at most), worked out once per clip and frame rate."""
        c = self.clip(clip)
        kept = self.__dict__.setdefault("_bounds", {})
        key = (c.name, float(fps))
        if key not in kept:
            lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
            times = self.times(c.name, fps)
            if len(times) > BOUNDS_POSES:
                times = np.linspace(times[0], times[-1], BOUNDS_POSES)
            for t in times:
                with np.errstate(over="ignore", invalid="ignore"):
                    p = self._posed(self._pose(c, float(t)))[0]
                if not np.isfinite(p).all():
                    raise ModelError(self.name, None, f"clip {c.name!r} moves vertices to infinity or NaN at {t:g} s")
                lo, hi = np.minimum(lo, p.min(axis=0)), np.maximum(hi, p.max(axis=0))
            kept[key] = np.stack([lo, hi])
        return kept[key].copy()


def load_animation(source, name: str | None = None) -> Animation:
    """An :class:`Animation` of a glTF / GLB file (a path or its bytes)."""
    if isinstance(source, (bytes, bytearray, memoryview)):
        label = name or "<bytes>"
        rig = read_rig(bytes(source), label)
    else:
        path = Path(source)
        label = name or path.name
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise ModelError(str(path), None, exc.strerror or str(exc)) from None
        rig = read_rig(data, label, path.parent)
    return Animation(rig, Path(label).stem)


def clip_camera(anim: Animation, clip=None, fps: float = 30.0, aspect: float = 1.0, camera=None,
                yaw: float = 0.0, pitch: float = 0.0):
    """The camera of a whole clip: it frames the box every frame lies in, so it holds
    still while the model moves (no pumping). ``camera``: None, "fit" or "sphere" (the
    fit camera, from the model seen turned by ``yaw`` and ``pitch`` degrees: the camera
    goes round the box instead, so nothing turns about a centre that moves), a factory
    ``(mesh, aspect, model) -> Camera`` (``--view``) given the box, or a
    :class:`~toonshade.camera.Camera` or "thesis", used as they are."""
    from dataclasses import replace

    from .camera import fit_camera
    if camera not in (None, "fit", "sphere") and not callable(camera):
        return camera
    lo, hi = anim.bounds(clip, fps)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    box = Mesh(positions=corners, indices=np.zeros((0, 3)), name=anim.name)
    if callable(camera):
        cam = camera(box, aspect, None)
    else:
        from .camera import rotation_x, rotation_y
        turn = rotation_x(math.radians(pitch)) @ rotation_y(math.radians(yaw))
        cam = fit_camera(box, aspect, direction=tuple(turn[:3, :3].T @ np.array([0.0, 1.0, 2.5])))
    return replace(cam, framing="fit")                   # drawn as the fit camera of a still is


def frames(renderer, anim: Animation, clip=None, fps: float = 30.0, loop: bool = False, **render_kwargs):
    """The rendered frames (each an (H, W, 4) uint8 array) of ``clip`` at ``fps``, one at
    a time, under one camera (:func:`clip_camera` of ``camera``, ``yaw`` and ``pitch``), or
    through the file's camera called ``camera`` (:meth:`Animation.camera_at`, following its node)."""
    c = anim.clip(clip)
    times = anim.times(c.name, fps, loop)
    camera = render_kwargs.get("camera")
    if isinstance(camera, str) and camera not in ("fit", "sphere", "thesis"):       # the file's own camera
        anim.camera_at(camera, float(times[0]), c.name)                            # (checked before a frame)
        return (renderer.render(anim.mesh_at(t, c.name), **{**render_kwargs, "camera": anim.camera_at(camera, t, c.name)})
                for t in times)
    size = render_kwargs.get("size") or (renderer.width, renderer.height)
    turn = {k: float(render_kwargs.pop(k, 0.0) or 0.0) for k in ("yaw", "pitch")}
    render_kwargs["camera"] = clip_camera(anim, c.name, fps, size[0] / size[1], camera, **turn)
    return (renderer.render(anim.mesh_at(t, c.name), **render_kwargs) for t in times)


__all__ = ["Animation", "ClipError", "clip_camera", "frames", "load_animation", "sample", "trs_matrices"]
