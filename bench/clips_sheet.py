"""A contact sheet of animation clips in every preset: each row a preset, each column a time
of the clip (its first key to its last), for looking at skinned, morphing and moving models
drawn in motion (docs/clips-sheet.png).

    .venv/bin/python bench/clips_sheet.py OUT.png [--size 160] [--frames 5]

The clips: a generated tube bending on two joints (tests/gltf_files.py), the
Khronos SimpleSkin (tests/data/gltf, CC0) and two boxes moving on their nodes.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=Path)
    ap.add_argument("--size", type=int, default=160)
    ap.add_argument("--frames", type=int, default=5)
    a = ap.parse_args()
    from PIL import Image, ImageDraw

    import toonshade
    from gltf_files import bent_cylinder, moving_boxes
    from toonshade.motion import clip_camera
    from toonshade.styles import names
    clips = [("tube", bent_cylinder(degrees=110.0, rings=25, segments=20)),
             ("SimpleSkin", (ROOT / "tests" / "data" / "gltf" / "SimpleSkin.gltf").read_bytes()),
             ("boxes", moving_boxes())]
    styles = [n for n in names() if n != "thesis-original"]
    n, s = a.frames, a.size
    label_w, gap = 90, 12
    sheet = Image.new("RGB", (label_w + len(clips) * (n * s + gap), 24 + len(styles) * s), "white")
    draw = ImageDraw.Draw(sheet)
    with toonshade.Renderer(s, s) as r:
        for c, (name, data) in enumerate(clips):
            anim = toonshade.load_animation(data, name)
            clip = anim.clip()
            times = np.linspace(clip.start, clip.duration, n)
            cam = clip_camera(anim, None, 30.0, 1.0, pitch=-10.0)
            x0 = label_w + c * (n * s + gap)
            draw.text((x0 + 4, 6), f"{name}: {clip.name}, {clip.duration - clip.start:g} s", fill="black")
            for row, style in enumerate(styles):
                for k, t in enumerate(times):
                    img = r.render(anim.mesh_at(t), style=style, camera=cam)
                    sheet.paste(Image.fromarray(img[..., :3]), (x0 + k * s, 24 + row * s))
                if c == 0:
                    draw.text((6, 24 + row * s + s // 2), style, fill="black")
    sheet.save(a.out)
    print(f"{a.out}: {len(styles)} presets x {len(clips)} clips x {n} times")


if __name__ == "__main__":
    main()
