"""XML a model file holds, checked before any parser that builds a tree sees it.

Model formats never need a DOCTYPE, and entities are how a few hundred
bytes become gigabytes (billion laughs) or reach other files (XXE): a
DOCTYPE is refused, nesting is bounded (:data:`~toonshade.mesh.limits.MAX_DEPTH`),
and the text is streamed through expat in chunks, so the check itself
holds nothing. Element handlers see each start tag on the way (the 3MF
reader builds its arrays there).
"""
from __future__ import annotations

from typing import Callable, Iterable
from xml.parsers import expat

from .errors import ModelError
from .limits import MAX_DEPTH


def local(tag: str) -> str:
    """A tag or attribute name without its namespace prefix."""
    return tag.rpartition(":")[2]


def stream(chunks: Iterable[bytes], name: str, where: str, start: Callable | None = None,
           end: Callable | None = None, text: Callable | None = None) -> None:
    """Parse the XML of ``chunks`` (of the file ``name``, the part ``where``);
    ``start(local_name, attrs, place)``, ``end(local_name)`` and ``text(data)``
    are called as expat goes. Every fault is a :class:`ModelError` naming
    ``where``, its line and column."""
    parser = expat.ParserCreate()
    depth = [0]

    def place() -> str:
        return f"{where} line {parser.CurrentLineNumber}, column {parser.CurrentColumnNumber + 1}"

    def on_start(tag, attrs):
        depth[0] += 1
        if depth[0] > MAX_DEPTH:
            raise ModelError(name, place(), f"XML nested deeper than {MAX_DEPTH} levels")
        if start is not None:
            start(local(tag), attrs, place)

    def on_end(tag):
        depth[0] -= 1
        if end is not None:
            end(local(tag))

    def doctype(*_):
        raise ModelError(name, place(), "a DOCTYPE (model files need none; entities are not read)")

    parser.StartElementHandler = on_start
    parser.EndElementHandler = on_end
    if text is not None:
        parser.CharacterDataHandler = text
    parser.StartDoctypeDeclHandler = doctype
    parser.EntityDeclHandler = doctype
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    try:
        for chunk in chunks:
            parser.Parse(chunk, False)
        parser.Parse(b"", True)
    except expat.ExpatError as exc:
        raise ModelError(name, f"{where} line {exc.lineno}, column {exc.offset + 1}",
                         f"not well-formed XML ({expat.ErrorString(exc.code)})") from None
