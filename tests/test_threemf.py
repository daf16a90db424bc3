"""The 3MF reader (toonshade.mesh.threemf): trimesh's geometry for what both
read, colours, and the limits counted through the object graph before work."""
from __future__ import annotations

import io
import zipfile

import numpy as np
import pytest

import toonshade
from toonshade.mesh import threemf
from toonshade.mesh.errors import ModelError

CORE = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"
RELS = ('<?xml version="1.0" encoding="UTF-8"?><Relationships xmlns="http://schemas.openxmlformats.org/package/2006/'
        'relationships"><Relationship Target="/3D/3dmodel.model" Id="rel0" '
        'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>')
TRIANGLE = ('<mesh><vertices><vertex x="0" y="0" z="0"/><vertex x="1" y="0" z="0"/><vertex x="0" y="1" z="0"/>'
            '</vertices><triangles><triangle v1="0" v2="1" v3="2"/></triangles></mesh>')
TETRA = ('<mesh><vertices><vertex x="0" y="0" z="0"/><vertex x="2" y="0" z="0"/><vertex x="0" y="3" z="0"/>'
         '<vertex x="0" y="0" z="4"/></vertices><triangles><triangle v1="0" v2="2" v3="1"/>'
         '<triangle v1="0" v2="1" v3="3" pid="9" p1="1"/><triangle v1="1" v2="2" v3="3" pid="9" p1="0"/>'
         '<triangle v1="0" v2="3" v3="2"/></triangles></mesh>')


def archive(model: str, extra: dict | None = None, prolog: str = '<?xml version="1.0" encoding="UTF-8"?>') -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("_rels/.rels", RELS)
        z.writestr("3D/3dmodel.model", f'{prolog}<model unit="millimeter" xmlns="{CORE}">{model}</model>')
        for name, text in (extra or {}).items():
            z.writestr(name, text)
    return out.getvalue()


def load(data: bytes, **kw):
    return toonshade.load(data, format="3mf", up="y", normals="flat", **kw)


SCENE = (f'<resources><basematerials id="9"><base name="red" displaycolor="#FF0000"/>'
         f'<base name="teal" displaycolor="#00808080"/></basematerials>'
         f'<object id="1" type="model">{TETRA}</object>'
         '<object id="2" type="model"><components><component objectid="1" transform="1 0 0 0 1 0 0 0 1 5 0 0"/>'
         '<component objectid="1" transform="0 1 0 -1 0 0 0 0 1 0 7 0"/></components></object>'
         '<object id="3" type="model"><components><component objectid="2" transform="2 0 0 0 2 0 0 0 2 0 0 1"/>'
         '</components></object></resources>'
         '<build><item objectid="3"/><item objectid="1" transform="-1 0 0 0 1 0 0 0 1 0 0 -9"/></build>')


def test_geometry_is_trimeshs():
    """Nested components, build transforms and a mirroring item: the same triangles as trimesh's reader."""
    trimesh = pytest.importorskip("trimesh")
    data = archive(SCENE)
    ours = load(data)
    theirs = trimesh.util.concatenate(trimesh.load(io.BytesIO(data), file_type="3mf", force="scene").dump())
    assert ours.triangle_count == len(theirs.faces) == 12

    def corner_sets(tri):                      # each triangle's corners in a fixed order, the triangles sorted
        tri = np.round(np.sort(tri.view([("", tri.dtype)] * 3).reshape(tri.shape[:2]), axis=1).view(tri.dtype), 5)
        return np.array(sorted(tuple(t.reshape(-1)) for t in tri.reshape(len(tri), 3, 3)))
    np.testing.assert_allclose(corner_sets(np.asarray(ours.positions, np.float64)[np.asarray(ours.indices)]),
                               corner_sets(theirs.vertices[theirs.faces]), atol=1e-5)


def test_mirroring_item_keeps_the_outside_out():
    mesh = load(archive(SCENE))
    tri = np.asarray(mesh.positions, np.float64)[np.asarray(mesh.indices)]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    for lo in (0, 4, 8):                      # each placed tetrahedron: its normals point away from its centre
        part = tri[lo:lo + 4] if lo < 8 else tri[8:12]
        centre = part.reshape(-1, 3).mean(axis=0)
        outward = ((part.mean(axis=1) - centre) * normal[lo:lo + 4]).sum(axis=1)
        assert (outward > 0).all(), lo


def test_base_materials_are_the_triangles_colours():
    mesh = load(archive(SCENE))
    colours = {m.name: m.color for m in mesh.materials}
    assert colours["red"] == (1.0, 0.0, 0.0) and colours["teal"] == pytest.approx((0.0, 128 / 255, 128 / 255))
    used = {mesh.materials[i].name for i in np.unique(mesh.material_ids)}
    assert used == {"", "red", "teal"}
    assert (mesh.material_ids == 0).sum() == 6            # two triangles of each of three placements have none


def test_the_triangle_export_of_trimesh_reads():
    trimesh = pytest.importorskip("trimesh")
    box = trimesh.creation.box()
    mesh = load(trimesh.exchange.threemf.export_3MF(box))
    assert mesh.triangle_count == 12
    np.testing.assert_allclose(np.sort(np.unique(np.round(mesh.positions, 6), axis=0), axis=0),
                               np.sort(np.unique(np.round(box.vertices, 6), axis=0), axis=0))


def _nested(levels: int, fan: int) -> str:
    objects = [f'<object id="0" type="model">{TRIANGLE}</object>']
    for k in range(1, levels + 1):
        kids = "".join(f'<component objectid="{k - 1}" transform="1 0 0 0 1 0 0 0 1 {i} 0 0"/>' for i in range(fan))
        objects.append(f'<object id="{k}" type="model"><components>{kids}</components></object>')
    return f'<resources>{"".join(objects)}</resources><build><item objectid="{levels}"/></build>'


def test_placement_bomb_refused_from_the_graph():
    """A few kB placing a triangle 10^12 times: refused where the count passes the limit, before any placing."""
    data = archive(_nested(12, 10))
    assert len(data) < 4000
    with pytest.raises(ModelError, match=r"3dmodel\.model. line 1, column \d+: the object places [\d,]+ objects, "
                                         r"more than the limit of 100,000"):
        load(data)


def test_placement_limit_is_the_stated_one(monkeypatch):
    items = "".join(f'<item objectid="1" transform="1 0 0 0 1 0 0 0 1 {i} 0 0"/>' for i in range(50))
    data = archive(f'<resources><object id="1" type="model">{TRIANGLE}</object></resources><build>{items}</build>')
    assert load(data).triangle_count == 50
    monkeypatch.setattr(threemf, "MAX_PLACEMENTS", 49)
    with pytest.raises(ModelError, match="the build places 50 objects, more than the limit of 49"):
        load(data)


def test_placed_triangles_count_against_max_triangles():
    data = archive(_nested(3, 10))                         # 1,000 placed triangles, 1 stored
    assert load(data, max_triangles=1000).triangle_count == 1000
    with pytest.raises(ModelError, match=r"placed meshes would have 1,000 triangles, more than the limit of 999"):
        load(data, max_triangles=999)


def test_component_cycle_refused():
    model = ('<resources><object id="1" type="model"><components><component objectid="2"/></components></object>'
             '<object id="2" type="model"><components><component objectid="1"/></components></object></resources>'
             '<build><item objectid="1"/></build>')
    with pytest.raises(ModelError, match=r"line 1, column \d+: object '1' contains itself \(a cycle of components\)"):
        load(archive(model))


ITEM = '<build><item objectid="1"/></build>'
BAD_INDEX = TRIANGLE.replace('v3="2"', 'v3="7"')
NAN = TRIANGLE.replace('x="1"', 'x="nan"')
WORD = TRIANGLE.replace('x="1"', 'x="one"')


@pytest.mark.parametrize("model, message", [
    (f'<resources><object id="1">{TRIANGLE}</object></resources><build><item objectid="4"/></build>',
     "no object with id '4'"),
    (f'<resources><object id="1">{BAD_INDEX}</object></resources>{ITEM}', "vertex index 7 out of range"),
    (f'<resources><object id="1">{NAN}</object></resources>{ITEM}', "non-finite vertex coordinate"),
    (f'<resources><object id="1">{WORD}</object></resources>{ITEM}', "x = 'one' is not a number"),
    (f'<resources><object id="1">{TRIANGLE}</object></resources><build><item objectid="1" transform="1 2"/></build>',
     "transform has 2 numbers, 3MF needs 12"),
    (f'<resources><object id="1">{TRIANGLE}</object></resources><build></build>', "the build places no mesh"),
    (f'<resources><object id="1">{TRIANGLE}</object><object id="1">{TRIANGLE}</object></resources>',
     "a second object with id '1'"),
    ('<resources>' + "<a>" * 300 + "</a>" * 300 + '</resources>', "XML nested deeper than 256 levels"),
    ('<resources><object id="1"', "not well-formed XML"),
])
def test_bad_files_name_the_place(model, message):
    with pytest.raises(ModelError, match=r"^<bytes>: (.3D/3dmodel\.model. line \d+, column \d+: )?.*" + message.replace("(", r"\(")):
        load(archive(model))


def test_entities_refused():
    """A billion-laughs DOCTYPE: refused at the DOCTYPE, nothing expanded."""
    prolog = ('<?xml version="1.0"?><!DOCTYPE model [<!ENTITY a "aaaaaaaaaa">' +
              "".join(f'<!ENTITY {c} "{("&" + p + ";") * 10}">' for p, c in zip("abcdefgh", "bcdefghi")) + ']>')
    with pytest.raises(ModelError, match=r"line 1, column \d+: a DOCTYPE \(model files need none"):
        load(archive(f'<resources><object id="1" name="&i;">{TRIANGLE}</object></resources>', prolog=prolog))


def test_inflated_size_limit(monkeypatch):
    data = archive(f'<resources><object id="1">{TRIANGLE}</object></resources><build><item objectid="1"/></build>'
                   + " " * 5000)
    assert load(data).triangle_count == 1
    monkeypatch.setattr(threemf, "MAX_ARCHIVE_BYTES", 4000)
    with pytest.raises(ModelError, match=r"the archive would inflate to [\d,]+ bytes \(limit 4,000\)"):
        load(data)
