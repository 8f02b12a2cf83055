"""What a CAD export says about itself: a STEP file's length unit, and the bodies a file holds.

A STEP file states its length unit in its representation context (ISO 10303-41): an SI unit
with a prefix (``SI_UNIT(.MILLI.,.METRE.)``) or a conversion-based one (``CONVERSION_BASED_UNIT
('INCH', …)``). cascadio (OpenCASCADE) applies it and hands the tessellation over in metres;
:func:`step_length_unit` reads the same records so that the run can say which unit it read and
``units`` can override it.

A file may hold several bodies: the products of an assembly (several meshes in the loaded
scene) or several solids of one product (one mesh of several closed shells, as cascadio merges
them). :func:`split_bodies` lists them as connected pieces of surface; :func:`choose_body` takes
the one the user names, or refuses with the list.

:func:`load_step` tessellates a STEP file as trimesh's own STEP loader does (cascadio to a GLB,
the GLB to a Scene), but imports cascadio itself, at the first STEP file read: the CLI keeps
trimesh from importing it at start-up (:mod:`kcdesign.deferred`).
"""

from __future__ import annotations

import os
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from kcdesign import deferred
from kcdesign.errors import InputError, MissingDependency

#: Metres per length unit a STEP file may state, by the name kcdesign reports it under.
_SI_PREFIX_M = {"": 1.0, "MILLI": 1e-3, "CENTI": 1e-2, "DECI": 1e-1, "MICRO": 1e-6, "KILO": 1e3}
_PREFIX_NAME = {"": "m", "MILLI": "mm", "CENTI": "cm", "DECI": "dm", "MICRO": "um", "KILO": "km"}
_CONVERSION_M = {"INCH": ("in", 0.0254), "FOOT": ("ft", 0.3048), "MIL": ("mil", 25.4e-6)}

_GLOBAL_UNITS = re.compile(r"GLOBAL_UNIT_ASSIGNED_CONTEXT\s*\(\s*\(([^)]*)\)", re.IGNORECASE)


@dataclass(frozen=True)
class StepUnit:
    """A STEP file's length unit: its name (``"mm"``, ``"in"``) and its size in metres."""

    name: str
    metres: float


def step_length_unit(path: str | Path) -> StepUnit | None:
    """The length unit a STEP file states, or None when it states none kcdesign recognises.

    Every representation context's ``GLOBAL_UNIT_ASSIGNED_CONTEXT`` is read; when they disagree
    (an assembly of parts in mm and in inches) the unit is ambiguous and None is returned —
    OpenCASCADE still converts each part by its own unit.

    Example
    -------
    >>> step_length_unit("bracket.step")  # doctest: +SKIP
    StepUnit(name='in', metres=0.0254)
    """
    text = Path(path).read_text(encoding="latin-1")
    found: set[StepUnit] = set()
    for match in _GLOBAL_UNITS.finditer(text):
        for ref in re.findall(r"#(\d+)", match.group(1)):
            unit = _length_unit_of(text, ref)
            if unit is not None:
                found.add(unit)
    return found.pop() if len(found) == 1 else None


def _entity(text: str, ref: str) -> str | None:
    m = re.search(rf"(?:^|;)\s*#{ref}\s*=\s*(.*?);", text, re.DOTALL)
    return m.group(1) if m else None


def _length_unit_of(text: str, ref: str) -> StepUnit | None:
    record = _entity(text, ref)
    if record is None or not re.search(r"LENGTH_UNIT\s*\(", record, re.IGNORECASE):
        return None
    conv = re.search(r"CONVERSION_BASED_UNIT\s*\(\s*'([^']*)'", record, re.IGNORECASE)
    if conv:
        key = conv.group(1).strip().upper()
        return StepUnit(*_CONVERSION_M[key]) if key in _CONVERSION_M else None
    si = re.search(r"SI_UNIT\s*\(\s*(\$|\.(\w+)\.)\s*,\s*\.METRE\.", record, re.IGNORECASE)
    if si:
        prefix = (si.group(2) or "").upper()
        if prefix in _SI_PREFIX_M:
            return StepUnit(_PREFIX_NAME[prefix], _SI_PREFIX_M[prefix])
    return None


def load_step(path: str | Path) -> trimesh.Scene:
    """A STEP file tessellated by cascadio (OpenCASCADE), as a Scene in metres, unprocessed.

    The same steps, arguments and tolerances as trimesh's loader
    (``trimesh.load(path, process=False)`` through ``trimesh.exchange.cascade.load_step``, trimesh
    5.2), so the mesh is the same to the bit (tests/geometry/test_cad_input.py compares them):
    the file copied to ``data.step`` in a temporary folder, ``cascadio.step_to_glb(…,
    merge_primitives=True, tol_relative=False)`` with cascadio's default linear and angular
    tolerances, the GLB read with ``merge_primitives=True`` (one mesh per STEP product), and, as
    ``trimesh.load`` does for a one-mesh STEP scene, the scene's metadata copied to that mesh.

    Raises
    ------
    MissingDependency
        cascadio is not installed (the ``kcdesign[step]`` extra).
    Exception
        Whatever cascadio or the GLB reader raise for a file they cannot read (the caller turns
        it into an :class:`InputError`).
    """
    cascadio = deferred.load("cascadio")  # imported here, at the first STEP read
    if cascadio is None:
        raise MissingDependency(
            f"reading STEP ({Path(path).name}) needs cascadio: pip install kcdesign[step], "
            "or export the part as STL"
        )
    with tempfile.TemporaryDirectory() as folder:
        step = os.path.join(folder, "data.step")
        with open(path, "rb") as src, open(step, "wb") as dst:
            dst.write(src.read())
        glb = os.path.join(folder, "converted.glb")
        cascadio.step_to_glb(step, glb, merge_primitives=True, tol_relative=False)
        with open(glb, "rb") as f:
            scene = trimesh.load_scene(f, file_type="glb", merge_primitives=True, process=False)
    if len(scene.geometry) == 1:
        next(iter(scene.geometry.values())).metadata.update(scene.metadata)
    return scene


@dataclass(frozen=True)
class Body:
    """One body of a file: a connected piece of surface, with its name in the file."""

    name: str
    mesh: trimesh.Trimesh
    """In the file's units (metres for STEP), vertices merged."""

    def volume(self) -> float | None:
        """Enclosed volume in the file's units cubed, or None when the surface is not closed."""
        m = self.mesh
        return abs(float(m.volume)) if m.is_watertight else None

    def describe(self, metres_per_unit: float) -> str:
        """``'name': 600 mm³, 20 × 10 × 3 mm`` (``open surface`` when it encloses nothing)."""
        mm = metres_per_unit * 1e3
        ext = np.ptp(np.asarray(self.mesh.vertices), axis=0) * mm
        vol = self.volume()
        what = "open surface" if vol is None else f"{vol * mm**3:.4g} mm³"
        return f"{self.name!r}: {what}, {' × '.join(f'{e:.4g}' for e in ext)} mm"


def split_bodies(loaded: trimesh.Scene | trimesh.Trimesh, default_name: str) -> list[Body]:
    """The bodies of a loaded file, in file order: each mesh of a scene (placed by the scene's
    transforms), split into its connected pieces of surface.

    A piece's name is its mesh's name in the file, with ``#k`` appended when the mesh holds
    several pieces (several solids of one STEP product). Pieces are found after merging
    duplicated vertices, so a mesh stored as separate triangles (every STL) is one piece per
    closed shell.
    """
    if isinstance(loaded, trimesh.Scene):
        meshes = [
            (str(g.metadata.get("name") or default_name), g)
            for g in loaded.dump(concatenate=False)
            if isinstance(g, trimesh.Trimesh) and len(g.faces)
        ]
    else:
        meshes = [(default_name, loaded)]
    bodies: list[Body] = []
    for name, mesh in meshes:
        mesh.merge_vertices()
        labels = trimesh.graph.connected_component_labels(
            mesh.face_adjacency, node_count=len(mesh.faces)
        )
        n = int(labels.max()) + 1 if len(labels) else 0
        if n <= 1:
            bodies.append(Body(name, mesh))
            continue
        # label numbers follow the lowest face index of each piece: file order
        for k in range(n):
            piece = mesh.submesh([np.flatnonzero(labels == k)], append=True, repair=False)
            bodies.append(Body(f"{name}#{k + 1}", piece))
    return bodies


def choose_body(
    bodies: list[Body], body: int | str | None, *, source: str, metres_per_unit: float
) -> Body:
    """The body the user chose: its 1-based number in the listing, its name, or ``"largest"``
    (the largest enclosed volume).

    Raises
    ------
    InputError
        Several bodies and no choice, a number out of range, a name not in the file; the message
        lists the bodies with their volumes and sizes and says how to choose.
    """
    if len(bodies) == 1 and body in (None, 1, "largest", bodies[0].name):
        return bodies[0]
    listing = "; ".join(f"{i} {b.describe(metres_per_unit)}" for i, b in enumerate(bodies, 1))
    how = (
        "choose one with [part] body = N (its number), body = 'NAME' or body = 'largest' "
        "(--body on the command line)"
    )
    if body is None:
        raise InputError(
            f"{source} holds {len(bodies)} bodies: {listing}; {how}", parameter="[part] body"
        )
    if isinstance(body, int) and not isinstance(body, bool):
        if 1 <= body <= len(bodies):
            return bodies[body - 1]
        held = f"{len(bodies)} bodies" if len(bodies) > 1 else "one body"
        raise InputError(
            f"[part] body = {body}: {source} holds {held} ({listing}); {how}",
            parameter="[part] body",
        )
    key = str(body).strip()
    if key.lower() == "largest":
        return max(bodies, key=lambda b: b.volume() or 0.0)
    named = [b for b in bodies if b.name == key] or [
        b for b in bodies if b.name.lower() == key.lower()
    ]
    if len(named) == 1:
        return named[0]
    why = "several bodies are" if named else "no body is"
    raise InputError(
        f"[part] body = {key!r}: {why} named so in {source} ({listing}); {how}",
        parameter="[part] body",
    )
