"""GLSL ES 1.00 (WebGL 1, three.js r73) -> desktop GLSL 3.30 core.

The user's text is never rewritten: a preamble of ``#define``\\s in front of
it maps the ES names onto their desktop equivalents (``attribute`` -> ``in``,
``varying`` -> ``out``/``in``, ``texture2D`` -> ``texture``, ``gl_FragColor``
-> a declared output). ``precision`` statements are valid desktop GLSL and
stay as they are. :func:`preamble` returns the text and how many lines it
has, so compile errors can be moved back into the user's own numbering.
"""
from __future__ import annotations

VERSION = "#version 330 core"
FRAG_OUTPUT = "toonshade_FragColor"

_COMMON = [
    "#define texture2D texture",
    "#define texture2DProj textureProj",
    "#define texture2DLod textureLod",
    "#define texture2DProjLod textureProjLod",
    "#define textureCube texture",
    "#define textureCubeLod textureLod",
]
_VERTEX = ["#define attribute in", "#define varying out"]
_FRAGMENT = ["#define varying in", f"#define gl_FragColor {FRAG_OUTPUT}",
             f"layout(location = 0) out vec4 {FRAG_OUTPUT};"]


def preamble(stage: str, extra: str = "") -> str:
    """The lines put in front of a GLSL ES 1.00 shader of ``stage``
    ('vertex' | 'fragment'), then ``extra`` (e.g. three.js's built-in
    declarations). Ends with a newline."""
    if stage not in ("vertex", "fragment"):
        raise ValueError(f"stage must be 'vertex' or 'fragment', not {stage!r}")
    lines = [VERSION, *_COMMON, *(_VERTEX if stage == "vertex" else _FRAGMENT)]
    text = "\n".join(lines) + "\n"
    if extra:
        text += extra if extra.endswith("\n") else extra + "\n"
    return text


def translate(source: str, stage: str, extra: str = "") -> tuple[str, int]:
    """(desktop source, number of preamble lines before the user's line 1)."""
    head = preamble(stage, extra)
    return head + source, head.count("\n")
