"""`toonshade info`: what a model file holds."""
from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import click
import numpy as np

from ..mesh.load import FORMATS
from .options import load_kwargs, load_options


def describe(mesh, file: str) -> dict:
    """The facts `info` prints, as plain JSON-able data."""
    lo, hi = (np.asarray(b, dtype=float) for b in mesh.bounds())
    counts = np.bincount(mesh.material_ids, minlength=len(mesh.materials)) if mesh.triangle_count else []
    materials = []
    for i, m in enumerate(mesh.materials):
        materials.append({
            "name": m.name,
            "color": [round(float(c), 4) if math.isfinite(c) else None for c in m.color],   # JSON has no NaN
            "texture": None if m.texture is None else [int(m.texture.shape[1]), int(m.texture.shape[0])],
            "triangles": int(counts[i]) if i < len(counts) else 0,
        })
    return {
        "file": file,
        "name": mesh.name,
        "format": mesh.source_format,
        "triangles": mesh.triangle_count,
        "vertices": mesh.vertex_count,
        "attributes": mesh.attributes(),
        "uv_layers": len(mesh.uv_layers),
        "materials": materials,
        "bounds": {"min": [round(float(x), 6) for x in lo], "max": [round(float(x), 6) for x in hi],
                   "size": [round(float(x), 6) for x in hi - lo]},
        "up": None if mesh.up is None else {"axis": mesh.up.axis, "why": mesh.up.why, "default": mesh.up.default},
        "front": None if mesh.front is None else {"turned": mesh.front.turned, "why": mesh.front.why},
        "extras": sorted(mesh.extras),
    }


def _vec(values) -> str:
    return "(" + ", ".join(f"{v:.4g}" for v in values) + ")"


def _text(facts: dict) -> str:
    lines = [facts["file"],
             f"  format      {facts['format']}",
             f"  triangles   {facts['triangles']:,}",
             f"  vertices    {facts['vertices']:,}",
             f"  attributes  {', '.join(facts['attributes'])}",
             f"  uv layers   {facts['uv_layers']}"]
    if facts["materials"]:
        lines.append(f"  materials   {len(facts['materials'])}")
        for i, m in enumerate(facts["materials"]):
            texture = f", texture {m['texture'][0]}x{m['texture'][1]}" if m["texture"] else ""
            lines.append(f"    [{i}] {m['name'] or '(unnamed)'}: colour {_vec(m['color'])}{texture}, "
                         f"{m['triangles']:,} triangles")
    else:
        lines.append("  materials   none")
    b = facts["bounds"]
    lines.append(f"  bounds      min {_vec(b['min'])}  max {_vec(b['max'])}  size {_vec(b['size'])}")
    if facts["up"]:
        lines.append(f"  up          {facts['up']['axis'].upper()}: {facts['up']['why']}")
    if facts["front"]:
        turned = "turned half round" if facts["front"]["turned"] else "as stored"
        lines.append(f"  front       {turned}: {facts['front']['why']}")
    if facts["extras"]:
        lines.append(f"  extras      {', '.join(facts['extras'])}")
    if facts.get("clips"):
        shown = ", ".join(f"{c['name']} ({c['start']:g}-{c['end']:g} s)" for c in facts["clips"])
        lines.append(f"  clips       {len(facts['clips'])}: {shown} (toonshade animate plays them)")
    if facts.get("cameras"):
        lines.append(f"  cameras     {', '.join(facts['cameras'])} (animate --camera NAME draws through one)")
    return "\n".join(lines)


def _clips(model: Path) -> tuple[list[dict], list[str]]:
    """A glTF's animation clips (what `toonshade animate` plays) and its cameras; a rig that
    cannot be played is a warning, the still's facts stand."""
    from ..mesh.errors import ModelError
    from ..motion import load_animation
    try:
        anim = load_animation(model)
    except ModelError as exc:
        click.echo(f"toonshade: warning: its animation cannot be played: {exc}", err=True)
        return [], []
    return [{"name": c.name, "start": round(c.start, 6), "end": round(c.duration, 6), "channels": len(c.channels)}
            for c in anim.rig.clips], anim.cameras


@click.command("info")
@click.argument("model", required=False, type=click.Path(dir_okay=True, path_type=Path))
@click.option("--example", "example", metavar="NAME", help="a model shipped with toonshade (see --list-examples)")
@click.option("--list-examples", is_flag=True, help="print the names of the shipped example models")
@click.option("--format", "format", type=click.Choice(sorted(FORMATS)), help="read as this format (default: by extension, then content)")
@click.option("--json", "as_json", is_flag=True, help="print machine-readable JSON")
@load_options
def command(model: Path | None, example: str | None, list_examples: bool, format: str | None, as_json: bool,
            **options) -> None:
    """Print what MODEL holds: format, triangle and vertex counts, attributes,
    UV layers, materials and bounds."""
    from .. import examples
    from ..mesh.load import load

    if list_examples:
        names = examples.names()
        if as_json:
            click.echo(json.dumps({n: examples.info(n).description for n in names}, indent=2))
        else:
            for n in names:
                click.echo(f"{n:<12} {examples.info(n).description}")
        return
    if (model is None) == (example is None):
        raise click.UsageError("give either MODEL or --example NAME")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if example is not None:
            mesh = (examples.load(example, **load_kwargs(options)) if format is None
                    else load(examples.path(example), format, **examples.load_options(load_kwargs(options))))
            file = f"example {example} ({examples.path(example).name})"
        else:
            mesh = load(model, format, **load_kwargs(options))
            file = str(model)
    for w in caught:
        click.echo(f"toonshade: warning: {w.message}", err=True)
    facts = describe(mesh, file)
    if model is not None and mesh.source_format in ("gltf", "glb"):
        facts["clips"], facts["cameras"] = _clips(model)
    click.echo(json.dumps(facts, indent=2) if as_json else _text(facts))
