"""Diffuse textures of three.js materials.

* format 3: ``mapDiffuse`` names an image file next to the model (r73 loads
  ``texturePath + mapDiffuse``, the texture path being the model's folder);
* format 4 Object JSON: a material's ``map`` is a texture uuid, the texture's
  ``image`` an image uuid, the image's ``url`` a file next to the model or a
  ``data:`` URL.

A missing file is a warning (the model still renders, untextured), as for
OBJ's ``map_Kd``; an unreadable image is a ModelError.
"""
from __future__ import annotations

import base64
import binascii
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from . import sidefiles
from .errors import ModelError
from .jsonparse import short
from .build import decode_image as _decode
from .mesh import Material


def read_image(name: str, place: str, folder: Path | None, url: Any) -> np.ndarray | None:
    """An image referenced by a three.js file, as (H, W, 4) uint8, or None
    (with a warning) where it cannot be found."""
    if not isinstance(url, str) or not url:
        raise ModelError(name, place, f"expected an image file name, got {short(url)}")
    if url.startswith("data:"):
        head, _, payload = url.partition(",")
        try:
            data = base64.b64decode(payload, validate=True) if head.endswith(";base64") else \
                payload.encode("latin-1")
        except (binascii.Error, UnicodeEncodeError, ValueError):
            raise ModelError(name, place, "texture data: URL is not valid base64") from None
        return _decode(name, place, "data: URL", data)
    if sidefiles.active() is not None:                         # load(side_files=...): never the disk
        data = sidefiles.lookup(url)
        if data is None:
            warnings.warn(f"{name}: {place}: texture {url!r} not found next to the model")
            return None
        return _decode(name, place, repr(url), data)
    if folder is None:
        warnings.warn(f"{name}: {place}: texture {url!r} not read (model given without a folder to look in)")
        return None
    target = folder / url.replace("\\", "/")
    if not target.is_file():
        warnings.warn(f"{name}: {place}: texture {url!r} not found next to the model")
        return None
    return _decode(name, place, repr(url), target.read_bytes())


def attach_format3_maps(materials: list[Material], name: str, place: str, folder: Path | None) -> None:
    """Load each material's ``mapDiffuse`` into ``Material.texture``."""
    for i, material in enumerate(materials):
        if "mapDiffuse" in material.extras:
            material.texture = read_image(name, f"{place}[{i}].mapDiffuse", folder,
                                          material.extras["mapDiffuse"])


def object_map(js: dict, entry: dict, name: str, place: str, folder: Path | None) -> np.ndarray | None:
    """The diffuse texture of an Object JSON material entry (``map`` uuid), or None."""
    uuid = entry.get("map")
    if uuid is None:
        return None
    textures = _by_uuid(js.get("textures"))
    images = _by_uuid(js.get("images"))
    if not isinstance(uuid, str) or uuid not in textures:
        raise ModelError(name, f"{place}.map", f"texture {uuid!r} is not in 'textures'")
    ti, texture = textures[uuid]
    image = texture.get("image")
    if not isinstance(image, str) or image not in images:
        raise ModelError(name, f"textures[{ti}].image", f"image {image!r} is not in 'images'")
    ii, entry_image = images[image]
    return read_image(name, f"images[{ii}].url", folder, entry_image.get("url"))


def _by_uuid(entries: Any) -> dict[str, tuple[int, dict]]:
    if not isinstance(entries, list):
        return {}
    return {e["uuid"]: (i, e) for i, e in enumerate(entries) if isinstance(e, dict) and isinstance(e.get("uuid"), str)}
