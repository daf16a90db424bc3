"""Small CAD files written here for the tests: a STEP box (a faceted B-rep, AP214) and a
COLLADA document (a box instanced twice, a red material, an up axis)."""
from __future__ import annotations


def step_box(size=(20.0, 10.0, 5.0)) -> bytes:
    """A box from the origin to ``size`` (millimetres) as a STEP faceted B-rep: six planar
    faces bounded by poly loops, what OpenCASCADE tessellates into 12 triangles."""
    sx, sy, sz = size
    corners = [(x, y, z) for z in (0.0, sz) for y in (0.0, sy) for x in (0.0, sx)]
    loops = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    lines: list[str] = []

    def ent(text: str) -> int:
        lines.append(f"#{len(lines) + 1}={text};")
        return len(lines)

    def point(p) -> int:
        return ent("CARTESIAN_POINT('',({:.1f},{:.1f},{:.1f}))".format(*p))

    def direction(d) -> int:
        return ent("DIRECTION('',({:.1f},{:.1f},{:.1f}))".format(*d))
    def refs(ids) -> str:
        return ",".join(f"#{i}" for i in ids)
    points = [point(p) for p in corners]
    faces = []
    for loop in loops:
        a, b, c = (corners[i] for i in loop[:3])
        u = [b[k] - a[k] for k in range(3)]
        v = [c[k] - a[k] for k in range(3)]
        n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
        n = [t / sum(s * s for s in n) ** 0.5 for t in n]
        u = [t / sum(s * s for s in u) ** 0.5 for t in u]
        placement = ent(f"AXIS2_PLACEMENT_3D('',#{point(a)},#{direction(n)},#{direction(u)})")
        plane = ent(f"PLANE('',#{placement})")
        poly = ent(f"POLY_LOOP('',({refs(points[i] for i in loop)}))")
        bound = ent(f"FACE_OUTER_BOUND('',#{poly},.T.)")
        faces.append(ent(f"FACE_SURFACE('',(#{bound}),#{plane},.T.)"))
    shell = ent(f"CLOSED_SHELL('',({refs(faces)}))")
    brep = ent(f"FACETED_BREP('box',#{shell})")
    axis = ent(f"AXIS2_PLACEMENT_3D('',#{point((0, 0, 0))},#{direction((0, 0, 1))},#{direction((1, 0, 0))})")
    n = len(lines)
    unc = ent(f"UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-07),#{n + 5},'distance_accuracy_value','')")
    ctx = ent(f"( GEOMETRIC_REPRESENTATION_CONTEXT(3) GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT((#{unc})) "
              f"GLOBAL_UNIT_ASSIGNED_CONTEXT((#{n + 3},#{n + 4},#{n + 5})) REPRESENTATION_CONTEXT('',''))")
    ent("( NAMED_UNIT(*) PLANE_ANGLE_UNIT() SI_UNIT($,.RADIAN.) )")
    ent("( NAMED_UNIT(*) SI_UNIT($,.STERADIAN.) SOLID_ANGLE_UNIT() )")
    ent("( LENGTH_UNIT() NAMED_UNIT(*) SI_UNIT(.MILLI.,.METRE.) )")
    rep = ent(f"FACETED_BREP_SHAPE_REPRESENTATION('',(#{brep},#{axis}),#{ctx})")
    app = ent("APPLICATION_CONTEXT('automotive design')")
    ent(f"APPLICATION_PROTOCOL_DEFINITION('international standard','automotive_design',2000,#{app})")
    context = ent(f"PRODUCT_CONTEXT('',#{app},'mechanical')")
    product = ent(f"PRODUCT('box','box','',(#{context}))")
    pdc = ent(f"PRODUCT_DEFINITION_CONTEXT('part definition',#{app},'design')")
    formation = ent(f"PRODUCT_DEFINITION_FORMATION('','',#{product})")
    pd = ent(f"PRODUCT_DEFINITION('design','',#{formation},#{pdc})")
    shape = ent(f"PRODUCT_DEFINITION_SHAPE('','',#{pd})")
    ent(f"SHAPE_DEFINITION_REPRESENTATION(#{shape},#{rep})")
    head = ("ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('a box'),'2;1');\n"
            "FILE_NAME('box.step','2026-12-22T00:00:00',(''),(''),'toonshade','toonshade','');\n"
            "FILE_SCHEMA(('AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }'));\nENDSEC;\nDATA;\n")
    return (head + "\n".join(lines) + "\nENDSEC;\nEND-ISO-10303-21;\n").encode("ascii")


BOX = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
BOX_TRIANGLES = [(0, 2, 3), (0, 3, 1), (4, 5, 7), (4, 7, 6), (0, 1, 5), (0, 5, 4),
                 (2, 6, 7), (2, 7, 3), (0, 4, 6), (0, 6, 2), (1, 3, 7), (1, 7, 5)]


def collada(up: str = "Z_UP", prolog: str = '<?xml version="1.0" encoding="utf-8"?>') -> bytes:
    """A unit box instanced twice (the second moved 3 along X), a red material, ``up``."""
    positions = " ".join(f"{x} {y} {z}" for x, y, z in BOX)
    indices = " ".join(str(i) for t in BOX_TRIANGLES for i in t)
    moved = "1 0 0 3 0 1 0 0 0 0 1 0 0 0 0 1"
    instance = ('<instance_geometry url="#box"><bind_material><technique_common><instance_material '
                'symbol="red" target="#red-material"/></technique_common></bind_material></instance_geometry>')
    return f"""{prolog}
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>{up}</up_axis></asset>
  <library_effects><effect id="red-effect"><profile_COMMON><technique sid="common"><lambert>
    <diffuse><color>1 0 0 1</color></diffuse></lambert></technique></profile_COMMON></effect></library_effects>
  <library_materials><material id="red-material" name="red"><instance_effect url="#red-effect"/></material>
  </library_materials>
  <library_geometries><geometry id="box"><mesh>
    <source id="box-positions"><float_array id="box-array" count="24">{positions}</float_array>
      <technique_common><accessor source="#box-array" count="8" stride="3"><param name="X" type="float"/>
      <param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    <vertices id="box-vertices"><input semantic="POSITION" source="#box-positions"/></vertices>
    <triangles count="12" material="red"><input semantic="VERTEX" source="#box-vertices" offset="0"/>
      <p>{indices}</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="scene">
    <node id="a">{instance}</node>
    <node id="b"><matrix>{moved}</matrix>{instance}</node>
  </visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
""".encode("utf-8")


def iges_box(size=(20.0, 10.0, 5.0), unit: tuple[int, str] = (2, "MM")) -> bytes:
    """A box from the origin to ``size`` (millimetres) as IGES 5.3: six bilinear rational
    B-spline surfaces (entity 128, untrimmed), what OpenCASCADE reads as six faces. The
    fixed 80-column layout: start (S), global (G), directory entries (D, two lines an
    entity), parameter data (P) and the terminate line (T)."""
    sx, sy, sz = size
    c = [(x, y, z) for z in (0.0, sz) for y in (0.0, sy) for x in (0.0, sx)]
    quads = [(0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 4, 5), (2, 3, 6, 7), (0, 2, 4, 6), (1, 3, 5, 7)]

    start = ["toonshade test box"]
    flag, unit_name = unit
    glob = (f"1H,,1H;,4Higes,7Hbox.igs,9Htoonshade,3H1.0,32,38,6,308,15,4Higes,1.0,{flag},"
            f"{len(unit_name)}H{unit_name},1,1.0,15H20261222.120000,0.001,100.0,4Hnone,4Hnone,11,0,"
            "15H20261222.120000;")
    params = []
    for q in quads:
        pts = ",".join("{:.1f},{:.1f},{:.1f}".format(*c[i]) for i in q)
        params.append(f"128,1,1,1,1,0,0,1,0,0,0.0,0.0,1.0,1.0,0.0,0.0,1.0,1.0,1.0,1.0,1.0,1.0,{pts},0.0,1.0,0.0,1.0;")
    p_lines: list[str] = []
    d_lines: list[str] = []
    for k, text in enumerate(params):
        first = len(p_lines) + 1
        de = 2 * k + 1
        body = [text[i:i + 64] for i in range(0, len(text), 64)]
        p_lines += [f"{chunk:<64}{de:>8}" for chunk in body]
        fields1 = [128, first, 0, 0, 0, 0, 0, 0, "00000000"]
        fields2 = [128, 0, 0, len(body), 0, "", "", "", 0]
        d_lines.append("".join(f"{f:>8}" for f in fields1))
        d_lines.append("".join(f"{f:>8}" for f in fields2))
    out = []
    for letter, rows, width in (("S", start, 72), ("G", [glob[i:i + 72] for i in range(0, len(glob), 72)], 72),
                                ("D", d_lines, 72), ("P", p_lines, 72)):
        out += [f"{row:<{width}}{letter}{n:>7}" for n, row in enumerate(rows, 1)]
    counts = f"S{1:>7}G{(len(glob) + 71) // 72:>7}D{len(d_lines):>7}P{len(p_lines):>7}"
    out.append(f"{counts:<72}T{1:>7}")
    return ("\n".join(out) + "\n").encode("ascii")
