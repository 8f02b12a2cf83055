"""Write the STEP test fixtures: prisms (a box and an L-bracket) as AP214 B-reps of planar faces.

No CAD kernel that writes STEP is installed (cascadio only reads), so the fixtures are written
as text: a MANIFOLD_SOLID_BREP whose CLOSED_SHELL holds one ADVANCED_FACE on a PLANE per face of
a straight extrusion of a simple polygon, with the product/context records a reader expects.
Run ``python tests/geometry/data/make_step.py`` to regenerate ``box.step`` and ``l-bracket.step``
(lengths in mm) after changing the shapes below; the tests compare them with the same prisms
built by trimesh.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: The fixtures: name → (outline in the XY plane, counter-clockwise, mm; extrusion height, mm).
SHAPES = {
    "box": ([(0, 0), (18, 0), (18, 18), (0, 18)], 0.7),
    "l-bracket": ([(0, 0), (30, 0), (30, 8), (8, 8), (8, 20), (0, 20)], 5.0),
}


def _fmt(x: float) -> str:
    s = repr(float(x))
    return s if "e" in s or "E" in s else s.rstrip("0") if "." in s else s + "."


class _Writer:
    def __init__(self) -> None:
        self.lines: list[str] = []

    def add(self, text: str) -> int:
        self.lines.append(text)
        return len(self.lines)

    def point(self, p) -> int:
        return self.add(f"CARTESIAN_POINT('',({','.join(_fmt(c) for c in p)}))")

    def direction(self, d) -> int:
        return self.add(f"DIRECTION('',({','.join(_fmt(c) for c in d)}))")


#: Length units a fixture may be written in: STEP unit record(s), the last being the length unit.
UNITS = {
    "mm": ("(LENGTH_UNIT() NAMED_UNIT(*) SI_UNIT(.MILLI.,.METRE.))",),
    # an inch is a conversion-based unit: 25.4 of the SI millimetre (ISO 10303-41)
    "inch": (
        "(LENGTH_UNIT() NAMED_UNIT(*) SI_UNIT(.MILLI.,.METRE.))",
        "LENGTH_MEASURE_WITH_UNIT(LENGTH_MEASURE(25.4),#{0})",
        "DIMENSIONAL_EXPONENTS(1.,0.,0.,0.,0.,0.,0.)",
        "(CONVERSION_BASED_UNIT('INCH',#{1}) LENGTH_UNIT() NAMED_UNIT(#{2}))",
    ),
}


def _prism_brep(w: _Writer, name: str, outline, height: float, offset=(0.0, 0.0)) -> int:
    """Add one MANIFOLD_SOLID_BREP of an extruded polygon (CCW, file units); its entity number."""
    xy = np.asarray(outline, dtype=float) + np.asarray(offset, dtype=float)
    n = len(xy)
    pts = [(*xy[i], 0.0) for i in range(n)] + [(*xy[i], height) for i in range(n)]
    verts = [w.add(f"VERTEX_POINT('',#{w.point(p)})") for p in pts]

    def edge(a: int, b: int) -> int:
        pa, pb = np.array(pts[a]), np.array(pts[b])
        d = pb - pa
        length = float(np.linalg.norm(d))
        vec = w.add(f"VECTOR('',#{w.direction(d / length)},{_fmt(length)})")
        line = w.add(f"LINE('',#{w.point(pa)},#{vec})")
        return w.add(f"EDGE_CURVE('',#{verts[a]},#{verts[b]},#{line},.T.)")

    bottom = [edge(i, (i + 1) % n) for i in range(n)]  # CCW seen from +z
    top = [edge(n + i, n + (i + 1) % n) for i in range(n)]
    vertical = [edge(i, n + i) for i in range(n)]

    def face(oriented: list[tuple[int, bool]], origin, normal, ref) -> int:
        oes = [w.add(f"ORIENTED_EDGE('',*,*,#{e},{'.T.' if s else '.F.'})") for e, s in oriented]
        loop = w.add(f"EDGE_LOOP('',({','.join(f'#{o}' for o in oes)}))")
        bound = w.add(f"FACE_OUTER_BOUND('',#{loop},.T.)")
        ax = w.add(
            f"AXIS2_PLACEMENT_3D('',#{w.point(origin)},#{w.direction(normal)},#{w.direction(ref)})"
        )
        plane = w.add(f"PLANE('',#{ax})")
        return w.add(f"ADVANCED_FACE('',(#{bound}),#{plane},.T.)")

    faces = [
        # bottom: outward -z, loop clockwise seen from +z (the bottom ring reversed)
        face([(bottom[i], False) for i in reversed(range(n))], pts[0], (0, 0, -1), (1, 0, 0)),
        face([(top[i], True) for i in range(n)], pts[n], (0, 0, 1), (1, 0, 0)),
    ]
    for i in range(n):
        j = (i + 1) % n
        d = xy[j] - xy[i]
        d = d / np.linalg.norm(d)
        normal = (d[1], -d[0], 0.0)  # right of a CCW edge is outside
        loop = [(bottom[i], True), (vertical[j], True), (top[i], False), (vertical[i], False)]
        faces.append(face(loop, pts[i], normal, (d[0], d[1], 0.0)))
    shell = w.add(f"CLOSED_SHELL('',({','.join(f'#{f}' for f in faces)}))")
    return w.add(f"MANIFOLD_SOLID_BREP('{name}',#{shell})")


def prism_step(name: str, outline: list[tuple[float, float]], height: float) -> str:
    """STEP text of the extrusion of ``outline`` (CCW, mm) from z = 0 to ``height`` mm."""
    return prisms_step(name, [(name, outline, height, (0.0, 0.0))])


def prisms_step(name: str, bodies, *, unit: str = "mm") -> str:
    """STEP text of one or more extruded prisms, each its own solid, in one shape representation.

    ``bodies``: (body name, outline CCW, height, (dx, dy) offset), lengths in ``unit``
    (a key of :data:`UNITS`).
    """
    w = _Writer()
    breps = [
        _prism_brep(w, body, outline, height, offset) for body, outline, height, offset in bodies
    ]
    return _step_text(w, name, breps, unit)


def _cylinder_brep(w: _Writer, name: str, radius: float, height: float) -> int:
    """Add one MANIFOLD_SOLID_BREP of a cylinder on the z axis from z = 0 to ``height``: two
    planar discs and one CYLINDRICAL_SURFACE face bounded by its two circles and a seam."""
    x, z = (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)

    def axis(origin, normal=z) -> int:
        return w.add(
            f"AXIS2_PLACEMENT_3D('',#{w.point(origin)},#{w.direction(normal)},#{w.direction(x)})"
        )

    v0 = w.add(f"VERTEX_POINT('',#{w.point((radius, 0.0, 0.0))})")
    v1 = w.add(f"VERTEX_POINT('',#{w.point((radius, 0.0, height))})")
    circles = []
    for zc, v in ((0.0, v0), (height, v1)):
        circle = w.add(f"CIRCLE('',#{axis((0.0, 0.0, zc))},{_fmt(radius)})")
        circles.append(w.add(f"EDGE_CURVE('',#{v},#{v},#{circle},.T.)"))
    vec = w.add(f"VECTOR('',#{w.direction(z)},{_fmt(height)})")
    line = w.add(f"LINE('',#{w.point((radius, 0.0, 0.0))},#{vec})")
    seam = w.add(f"EDGE_CURVE('',#{v0},#{v1},#{line},.T.)")

    def face(oriented: list[tuple[int, bool]], surface: int) -> int:
        oes = [w.add(f"ORIENTED_EDGE('',*,*,#{e},{'.T.' if s else '.F.'})") for e, s in oriented]
        loop = w.add(f"EDGE_LOOP('',({','.join(f'#{o}' for o in oes)}))")
        bound = w.add(f"FACE_OUTER_BOUND('',#{loop},.T.)")
        return w.add(f"ADVANCED_FACE('',(#{bound}),#{surface},.T.)")

    side = w.add(f"CYLINDRICAL_SURFACE('',#{axis((0.0, 0.0, 0.0))},{_fmt(radius)})")
    faces = [
        face([(circles[0], False)], w.add(f"PLANE('',#{axis((0.0, 0.0, 0.0), (0, 0, -1))})")),
        face([(circles[1], True)], w.add(f"PLANE('',#{axis((0.0, 0.0, height))})")),
        # (u, v) = (angle, height): along the bottom, up the seam, back along the top, down
        face([(circles[0], True), (seam, True), (circles[1], False), (seam, False)], side),
    ]
    shell = w.add(f"CLOSED_SHELL('',({','.join(f'#{f}' for f in faces)}))")
    return w.add(f"MANIFOLD_SOLID_BREP('{name}',#{shell})")


def cylinder_step(name: str, radius: float, height: float) -> str:
    """STEP text (mm) of a cylinder of ``radius`` on the z axis from z = 0 to ``height``: a
    curved face, whose tessellation depends on the reader's tolerances."""
    w = _Writer()
    return _step_text(w, name, [_cylinder_brep(w, name, radius, height)], "mm")


def _step_text(w: _Writer, name: str, breps: list[int], unit: str) -> str:
    """The whole file: the solids ``breps`` (already in ``w``) as one product's shape."""
    refs: list[int] = []
    for record in UNITS[unit]:
        refs.append(w.add(record.format(*refs)))
    mm = refs[-1]
    rad = w.add("(NAMED_UNIT(*) PLANE_ANGLE_UNIT() SI_UNIT($,.RADIAN.))")
    sr = w.add("(NAMED_UNIT(*) SI_UNIT($,.STERADIAN.) SOLID_ANGLE_UNIT())")
    unc = w.add(
        f"UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-07),#{mm},"
        "'distance_accuracy_value','confusion accuracy')"
    )
    ctx = w.add(
        f"(GEOMETRIC_REPRESENTATION_CONTEXT(3) GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT((#{unc})) "
        f"GLOBAL_UNIT_ASSIGNED_CONTEXT((#{mm},#{rad},#{sr})) REPRESENTATION_CONTEXT('',''))"
    )
    place = w.add(
        f"AXIS2_PLACEMENT_3D('',#{w.point((0, 0, 0))},#{w.direction((0, 0, 1))},"
        f"#{w.direction((1, 0, 0))})"
    )
    items = ",".join(f"#{b}" for b in breps)
    rep = w.add(f"ADVANCED_BREP_SHAPE_REPRESENTATION('',(#{place},{items}),#{ctx})")
    app = w.add("APPLICATION_CONTEXT('automotive design')")
    w.add(
        f"APPLICATION_PROTOCOL_DEFINITION('international standard','automotive_design',2000,#{app})"
    )
    pctx = w.add(f"PRODUCT_CONTEXT('',#{app},'mechanical')")
    prod = w.add(f"PRODUCT('{name}','{name}','',(#{pctx}))")
    w.add(f"PRODUCT_RELATED_PRODUCT_CATEGORY('part',$,(#{prod}))")
    pdf = w.add(f"PRODUCT_DEFINITION_FORMATION('','',#{prod})")
    pdc = w.add(f"PRODUCT_DEFINITION_CONTEXT('part definition',#{app},'design')")
    pd = w.add(f"PRODUCT_DEFINITION('design','',#{pdf},#{pdc})")
    pds = w.add(f"PRODUCT_DEFINITION_SHAPE('','',#{pd})")
    w.add(f"SHAPE_DEFINITION_REPRESENTATION(#{pds},#{rep})")
    data = "\n".join(f"#{i}={t};" for i, t in enumerate(w.lines, start=1))
    return (
        "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('kcdesign test fixture'),'2;1');\n"
        f"FILE_NAME('{name}.step','2026-01-01T00:00:00',('kcdesign'),(''),'','','');\n"
        "FILE_SCHEMA(('AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }'));\nENDSEC;\nDATA;\n"
        f"{data}\nENDSEC;\nEND-ISO-10303-21;\n"
    )


def main() -> None:
    here = Path(__file__).parent
    for name, (outline, height) in SHAPES.items():
        (here / f"{name}.step").write_text(prism_step(name, outline, height), encoding="ascii")


if __name__ == "__main__":
    main()
