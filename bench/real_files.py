"""Real files, first try: the default command on every shared fixture and on
real meshes from PyPI wheels (issue "Real files, first try").

Each model is drawn as `toonshade render MODEL` draws it (default style,
camera, up and front), as a tile of a contact sheet with its name and the up
axis and front the loader chose; the sheet is written to --out. Prints, per
model, the up axis and why, whether it was turned to face the camera, or the
one-line error; then how many were drawn at all. Whether a tile is upright
and shows the model's front is for the eye (the sheet).

    .venv/bin/python bench/real_files.py --out docs/real-files.png [--wheel PYBULLET.whl] [FILE ...]

``--wheel``: a pybullet wheel (``pip download pybullet --no-deps``); its
pybullet_data meshes listed in :data:`PYBULLET` are taken from it (zlib licence).
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import warnings
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "models"
#: robot, CAD and prop meshes of pybullet_data (paths inside the wheel's pybullet_data/)
PYBULLET = ["kuka_iiwa/meshes/link_0.stl", "kuka_iiwa/meshes/link_7.stl", "franka_panda/meshes/visual/link1.obj",
            "franka_panda/meshes/visual/link3.obj", "franka_panda/meshes/visual/hand.obj",
            "husky/meshes/base_link.stl", "husky/meshes/top_plate.stl", "husky/meshes/bumper.stl",
            "husky/meshes/wheel.stl", "gripper/meshes/GUIDE_WSG50_110.stl", "gripper/meshes/WSG50_110.stl",
            "l_finger.stl", "l_finger_tip.stl", "objects/mug.obj", "tray/tray_textured.obj", "duck.obj",
            "bunny.obj", "teddy_vhacd.obj", "samurai_monastry.obj", "lego/lego.obj", "jenga/jenga.obj",
            "table/table.obj", "racecar/meshes/chassis.stl", "soccerball.obj"]
TILE = 160


def from_wheel(wheel: Path, into: Path) -> list[Path]:
    """The :data:`PYBULLET` meshes (and the MTL and textures beside them) extracted from ``wheel``."""
    out = []
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        for rel in PYBULLET:
            member = f"pybullet_data/{rel}"
            if member not in names:
                print(f"  (not in the wheel: {rel})")
                continue
            folder = member.rsplit("/", 1)[0] + "/"
            for n in names:                      # the mesh's own folder: MTL, textures
                if n.startswith(folder) and "/" not in n[len(folder):] and not n.endswith((".urdf", ".sdf")):
                    z.extract(n, into)
            out.append(into / member)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("real-files.png"))
    ap.add_argument("--wheel", type=Path, default=None)
    ap.add_argument("files", nargs="*", type=Path)
    args = ap.parse_args()
    import numpy as np
    from PIL import Image, ImageDraw
    import toonshade
    from toonshade.camera import check_extent
    from toonshade.render import DEFAULT_STYLE
    files = sorted(p for p in SHARED.rglob("*") if p.suffix.lower() in
                   (".obj", ".ply", ".stl", ".off", ".glb", ".gltf", ".json", ".js", ".3mf")) if SHARED.exists() else []
    if not files:
        print("  (no shared fixtures: ../shared is absent)")
    tmp = tempfile.TemporaryDirectory()
    if args.wheel is not None:
        files += from_wheel(args.wheel, Path(tmp.name))
    files += args.files
    tiles, drawn = [], 0
    with toonshade.Renderer(TILE, TILE) as r:
        for f in files:
            label = f.name
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                try:
                    mesh = toonshade.load(f)
                    check_extent(mesh, str(f))
                    img = r.render(mesh, DEFAULT_STYLE)[..., :3]
                    drawn += 1
                    up, front = getattr(mesh, "up", None), getattr(mesh, "front", None)   # (older code: none)
                    note = "" if up is None else f"{up.axis.upper()} up{', turned' if front.turned else ''}"
                    print(f"{label:32s} {note:14s} " + ("" if up is None else f"{up.why}; {front.why}"))
                except toonshade.ToonshadeError as exc:
                    img = np.full((TILE, TILE, 3), 255, np.uint8)
                    note = "error"
                    print(f"{label:32s} error: {exc}")
            tile = Image.fromarray(np.ascontiguousarray(img))
            d = ImageDraw.Draw(tile)
            d.text((3, 2), label[:26], fill=(0, 0, 0))
            d.text((3, TILE - 12), note, fill=(90, 0, 0))
            tiles.append(tile)
    cols = 8
    rows = -(-len(tiles) // cols)
    sheet = Image.new("RGB", (cols * TILE, max(1, rows) * TILE), (255, 255, 255))
    for i, t in enumerate(tiles):
        sheet.paste(t, ((i % cols) * TILE, (i // cols) * TILE))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    sheet.save(args.out)
    print(f"drawn: {drawn} of {len(files)}; sheet: {args.out}")
    tmp.cleanup()


if __name__ == "__main__":
    sys.exit(main())
