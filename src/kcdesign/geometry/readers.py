"""Read a part from a file (mesh, STEP or point cloud) and pose it.

Formats: meshes STL, OBJ, PLY, OFF, GLB/glTF through trimesh; STEP/STP through the optional
extra ``kcdesign[step]`` (cascadio); point clouds CSV/TXT/XYZ (``x,y,z`` with optional
``nx,ny,nz``, with or without a header), XLSX (the thesis's format, ``kcdesign[xlsx]``), NPY and
PLY vertices. Numbers are millimetres unless ``units`` says otherwise; STEP carries its own unit
(which ``units`` overrides). A file of several bodies is read one body at a time (``body``). A
mesh is repaired where that is safe (:mod:`kcdesign.geometry.repair`), and says so.
"""

from __future__ import annotations

import contextlib
import importlib.util
import math
import os
import re
import sys
import tempfile
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import trimesh

from kcdesign.errors import InputError, MissingDependency, require_finite
from kcdesign.files import require_regular_file
from kcdesign.geometry.cad import choose_body, load_step, split_bodies, step_length_unit
from kcdesign.geometry.facecount import count_faces, refuse_too_many_faces
from kcdesign.geometry.normals import estimate_normals
from kcdesign.geometry.part import Part, pose_transform, resolve_mass
from kcdesign.geometry.repair import repair_mesh
from kcdesign.tolerances import (
    MAX_FILLED_HOLE_EDGES,
    MAX_MESH_FACES,
    NORMAL_LENGTH_TOL,
    PLAUSIBLE_SIZE_M,
    THIN_PART_SPACINGS,
)
from kcdesign.units import LENGTH_UNITS_M

#: Length units a file may be read in, with their size in metres (the table in kcdesign.units).
UNITS_M = LENGTH_UNITS_M

MESH_SUFFIXES = (".stl", ".obj", ".ply", ".off", ".glb", ".gltf")
STEP_SUFFIXES = (".step", ".stp")
CLOUD_SUFFIXES = (".csv", ".txt", ".xyz", ".xlsx", ".npy")

_SPLIT = re.compile(r"[,;\s]+")


def _one_line(exc: BaseException) -> str:
    """An exception's message cut to its first line (the CLI prints one line)."""
    text = str(exc).strip().splitlines()
    return (text[0] if text else type(exc).__name__)[:200]


def unit_scale(units: str) -> float:
    """Metres per unit of ``units`` (``"mm"`` → 0.001).

    Raises
    ------
    InputError
        An unknown unit.
    """
    key = str(units).strip().lower()
    if key not in UNITS_M:
        raise InputError(f"--units must be one of {', '.join(UNITS_M)}, got {units!r}")
    return UNITS_M[key]


class NumericRows(NamedTuple):
    """Rows of a text table with where they came from (:func:`read_numeric_rows`)."""

    values: np.ndarray
    """(n, m) float: the numbers."""
    lines: tuple[int, ...]
    """1-based line number in the file of each row."""
    header: tuple[str, ...] | None
    """The header line's field names (stripped, lower case), or None without a header."""


def read_numeric_table(path: str | Path, *, columns: Sequence[int] = (3, 6)) -> np.ndarray:
    """Rows of numbers from a text table (CSV, TXT): comma, semicolon, tab or space separated.

    One header line of names and ``#`` comments are skipped; every data row must have the
    same count of numbers, one of ``columns``, all finite. (:func:`read_numeric_rows` also
    gives the header and the line of each row.)

    Returns
    -------
    (n, m) float

    Raises
    ------
    InputError
        Missing or empty file, a row with the wrong count of columns, a field that is not a
        number, NaN or infinite values; the message names the file and the line.
    """
    return read_numeric_rows(path, columns=columns).values


def read_numeric_rows(path: str | Path, *, columns: Sequence[int] = (3, 6)) -> NumericRows:
    """:func:`read_numeric_table` with the header's names and the line number of every row.

    Raises
    ------
    InputError
        As :func:`read_numeric_table`.
    """
    p = require_regular_file(path, "table")  # a FIFO or /dev/zero would hang the read
    try:
        text = p.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError(f"{p} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{p} cannot be read as text: {_one_line(exc)}") from None
    rows: list[list[float]] = []
    lines: list[int] = []
    width = None
    header: tuple[str, ...] | None = None
    allowed = " or ".join(str(c) for c in columns)
    hint = " (x,y,z or x,y,z,nx,ny,nz)" if tuple(columns) == (3, 6) else ""
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        fields = [f for f in _SPLIT.split(line) if f]
        try:
            values = [float(f) for f in fields]
        except ValueError:
            if not rows and header is None:
                header = tuple(f.strip().lower() for f in fields)  # a header of column names
                continue
            raise InputError(f"{p}: line {lineno} is not a row of numbers: {line[:60]!r}") from None
        if width is None:
            if len(values) not in columns:
                raise InputError(
                    f"{p}: line {lineno} has {len(values)} columns; expected {allowed}{hint}"
                )
            width = len(values)
        elif len(values) != width:
            raise InputError(
                f"{p}: line {lineno} has {len(values)} columns, the rows before it {width}"
            )
        if not all(math.isfinite(v) for v in values):
            raise InputError(f"{p}: line {lineno} has a NaN or infinite value: {line[:60]!r}")
        rows.append(values)
        lines.append(lineno)
    if not rows:
        raise InputError(f"{p} is empty (no rows of numbers)")
    return NumericRows(np.array(rows, dtype=float), tuple(lines), header)


def is_number(text: str) -> bool:
    """Does ``text`` parse as a float (a data field, not a header's name)?"""
    try:
        float(text)
    except ValueError:
        return False
    return True


def unit_normals(normals: np.ndarray, where: str) -> np.ndarray:
    """Normalise normals given as input; refuse zero or far-from-unit ones.

    Raises
    ------
    InputError
        A zero normal, or one whose length differs from 1 by more than
        :data:`~kcdesign.tolerances.NORMAL_LENGTH_TOL`; names the 1-based row.
    """
    length = np.linalg.norm(normals, axis=1)
    bad = np.flatnonzero(np.abs(length - 1.0) > NORMAL_LENGTH_TOL)
    if len(bad):
        i = int(bad[0])
        kind = "zero" if length[i] == 0 else f"of length {length[i]:.4g}, not a unit vector"
        raise InputError(f"{where}: data row {i + 1} has a normal {kind} ({len(bad)} such rows)")
    return normals / length[:, None]


def _read_xlsx(p: Path) -> np.ndarray:
    if importlib.util.find_spec("openpyxl") is None:
        raise MissingDependency(f"reading {p} needs openpyxl: pip install kcdesign[xlsx]")
    import openpyxl

    try:
        book = openpyxl.load_workbook(p, read_only=True, data_only=True)
    except Exception as exc:  # openpyxl raises many types for a bad file
        raise InputError(f"{p} is not a readable XLSX workbook: {_one_line(exc)}") from None
    rows: list[list[float]] = []
    for r, row in enumerate(book.worksheets[0].iter_rows(values_only=True), start=1):
        cells = [c for c in row if c is not None and str(c).strip() != ""]
        if not cells:
            continue
        try:
            values = [float(c) for c in cells]
        except (TypeError, ValueError):
            if not rows:
                continue  # header
            raise InputError(f"{p}: row {r} is not a row of numbers") from None
        if len(values) not in (3, 6) or (rows and len(values) != len(rows[0])):
            raise InputError(f"{p}: row {r} has {len(values)} numbers; expected 3 or 6")
        if not all(math.isfinite(v) for v in values):
            raise InputError(f"{p}: row {r} has a NaN or infinite value")
        rows.append(values)
    book.close()
    if not rows:
        raise InputError(f"{p} is empty (no rows of numbers)")
    return np.array(rows)


def _read_cloud_table(p: Path) -> np.ndarray:
    suffix = p.suffix.lower()
    if suffix == ".xlsx":
        return _read_xlsx(p)
    if suffix == ".npy":
        try:
            a = np.load(p, allow_pickle=False)
        except (OSError, ValueError) as exc:
            raise InputError(f"{p} is not a readable NPY array: {_one_line(exc)}") from None
        if a.ndim != 2 or a.shape[1] not in (3, 6) or len(a) == 0:
            raise InputError(f"{p}: expected an (n, 3) or (n, 6) array, got shape {a.shape}")
        if not (np.issubdtype(a.dtype, np.floating) or np.issubdtype(a.dtype, np.integer)):
            raise InputError(  # complex: casting would drop the imaginary part silently
                f"{p}: the array holds {a.dtype} values; give real numbers (float or int)"
            )
        a = np.asarray(a, dtype=float)
        bad = np.flatnonzero(~np.isfinite(a).all(axis=1))
        if len(bad):
            raise InputError(f"{p}: row {bad[0] + 1} has a NaN or infinite value")
        return a
    return read_numeric_table(p)


@contextlib.contextmanager
def _native_output() -> Iterator[list[str]]:
    """Silence what native code (cascadio/OpenCASCADE) writes to file descriptors 1 and 2.

    The CLI prints one line per error; the STEP reader's own "Error: Failed to read STEP data"
    and "**** ERR StepFile ..." lines would otherwise surround it. Yields a list that holds the
    captured stderr text afterwards (for the error message).
    """
    captured: list[str] = []
    with contextlib.ExitStack() as stack:
        streams = []
        for stream, fd in ((sys.stdout, 1), (sys.stderr, 2)):
            try:
                stream.flush()
                saved = os.dup(fd)
            except (AttributeError, OSError, ValueError):
                continue
            tmp = stack.enter_context(tempfile.TemporaryFile(mode="w+b"))
            streams.append((fd, saved, tmp))
            os.dup2(tmp.fileno(), fd)
        try:
            yield captured
        finally:
            for fd, saved, tmp in streams:
                os.dup2(saved, fd)
                os.close(saved)
                tmp.seek(0)
                if fd == 2:
                    captured.append(tmp.read().decode("utf-8", "replace"))


def _load_mesh_file(p: Path) -> trimesh.Trimesh | trimesh.Scene | np.ndarray:
    """A Trimesh or Scene (file units, unprocessed) or, for a PLY without faces, the vertices."""
    suffix = p.suffix.lower()
    counted = count_faces(p, limit=MAX_MESH_FACES)  # before the reader holds it all
    if counted is not None:
        refuse_too_many_faces(p, counted[0], MAX_MESH_FACES, counted[1])
    try:
        with _native_output() as native:
            if suffix in STEP_SUFFIXES:  # imports cascadio now (MissingDependency without it)
                loaded = load_step(p)
            else:
                loaded = trimesh.load(str(p), process=False)
    except MissingDependency:
        raise
    except Exception as exc:  # trimesh raises many types for a malformed file
        reason = _one_line(native[0]) if native and native[0].strip() else _one_line(exc)
        raise InputError(f"{p} is not a readable {suffix[1:].upper()} file: {reason}") from None
    if isinstance(loaded, trimesh.Scene):
        if not any(
            isinstance(g, trimesh.Trimesh) and len(g.faces) for g in loaded.geometry.values()
        ):
            raise InputError(f"{p} contains no mesh (is it a {suffix[1:].upper()} file?)")
        faces = sum(len(getattr(g, "faces", ())) for g in loaded.geometry.values())
        refuse_too_many_faces(p, faces, MAX_MESH_FACES)  # STEP: known only once tessellated
        return loaded
    if isinstance(loaded, trimesh.PointCloud):
        return np.asarray(loaded.vertices, dtype=float)
    if not isinstance(loaded, trimesh.Trimesh):
        raise InputError(f"{p} contains no triangle mesh (found {type(loaded).__name__})")
    if len(loaded.faces) == 0:
        if len(loaded.vertices) == 0:
            raise InputError(f"{p} contains no mesh (is it a {suffix[1:].upper()} file?)")
        return np.asarray(loaded.vertices, dtype=float)
    refuse_too_many_faces(p, len(loaded.faces), MAX_MESH_FACES)  # an OBJ of polygons, …
    return loaded


def _require_finite_vertices(loaded: trimesh.Trimesh | trimesh.Scene, p: Path) -> None:
    """Refuse NaN or infinite vertex coordinates before any processing rounds them."""
    meshes = loaded.geometry.values() if isinstance(loaded, trimesh.Scene) else [loaded]
    for mesh in meshes:
        v = np.asarray(getattr(mesh, "vertices", np.zeros((0, 3))), dtype=float)
        if not np.isfinite(v).all():
            bad = int(np.flatnonzero(~np.isfinite(v).all(axis=1))[0])
            raise InputError(f"{p}: vertex {bad + 1} has a NaN or infinite coordinate")


def _step_units(p: Path, units: str | None, warnings: list[str]) -> tuple[str, float]:
    """The unit a STEP part is read in and the factor from cascadio's metres to metres.

    cascadio applies the file's own unit, so the factor is 1 unless ``units`` overrides it: then
    the file's numbers are taken in ``units`` (metres / the file's unit × ``units``).
    """
    stated = step_length_unit(p)
    if units is None:
        return (stated.name if stated else "file"), 1.0
    override = unit_scale(units)
    if stated is None:
        raise InputError(
            f"{p}: units = {units!r} overrides the file's length unit, but the file states none "
            "kcdesign can read (mm, m, cm, µm, inch, foot); remove units to read it as "
            "OpenCASCADE does, or re-export it in mm",
            parameter="[part] units",
        )
    if math.isclose(override, stated.metres, rel_tol=1e-12):
        return stated.name, 1.0
    warnings.append(
        f"{p.name} states its lengths in {stated.name}; read in {units} as units says "
        f"(× {override / stated.metres:.6g})"
    )
    return units, override / stated.metres


def _check_size(points_m: np.ndarray, p: Path, units: str) -> None:
    extent = float(np.ptp(points_m, axis=0).max())
    lo, hi = PLAUSIBLE_SIZE_M
    if not lo <= extent <= hi:
        read_as = "as its own unit" if units == "file" else f"in {units}"
        raise InputError(
            f"{p}: read {read_as} the part is {extent:.4g} m wide, which is implausible "
            f"(outside {lo * 1e6:g} µm to {hi:g} m); check --units (or [part] units)"
        )


def _com_input(com_mm: Sequence[float] | None) -> np.ndarray | None:
    if com_mm is None or len(com_mm) == 0:
        return None
    if len(com_mm) != 3:
        raise InputError(f"--com needs three numbers X,Y,Z in mm, got {list(com_mm)}")
    return np.array([require_finite(c, "--com") for c in com_mm]) * 1e-3


@dataclass(frozen=True)
class PartPose:
    """How a part file's frame turns into the part frame (thesis eq. 38), for :func:`read_part`
    and :func:`mesh_part`.

    Attributes
    ----------
    up : str
        The input axis that points up: ``z``, ``y``, ``x``, ``-z``, ``-y`` or ``-x``.
    rotation_deg : (3,) float, optional
        Extra rotation about x, y, z in degrees, applied after ``up``.
    com_mm : (3,) float, optional
        Centre of mass in the input frame, mm. Needed for an exact pose of a mesh that is not
        watertight or of a point cloud (otherwise estimated, with a warning).
    """

    up: str = "z"
    rotation_deg: Sequence[float] | None = None
    com_mm: Sequence[float] | None = None


def read_part(
    path: str | Path,
    *,
    units: str | None = None,
    pose: PartPose = PartPose(),
    mass_kg: float | None = None,
    density_kg_m3: float | None = None,
    density_label: str = "density",
    body: int | str | None = None,
    closed: bool = False,
) -> Part:
    """Read a mesh, STEP file or point cloud and pose it in the part frame.

    Parameters
    ----------
    path : str or Path
        The file; its suffix selects the reader (see the module docstring).
    units : str, optional
        The file's length unit (``mm``, ``m``, ``cm``, ``um``, ``in``). Default: mm, except
        GLB/glTF (metres, as the glTF standard says) and STEP (the unit the file states, see
        :func:`~kcdesign.geometry.cad.step_length_unit`; a given ``units`` overrides it, with a
        warning).
    pose : PartPose
        How the file's frame turns into the part frame: the axis that points up, an extra
        rotation, and a given centre of mass (default: z up, no rotation, the centre of mass
        from the geometry).
    mass_kg : float, optional
        Mass, kg (then the implied density is reported and checked).
    density_kg_m3 : float, optional
        Density, kg/m³, for mass = density × volume (watertight meshes only).
    density_label : str
        How the density is named in ``mass_source`` (``"silicon density"``).
    body : int or str, optional
        Which body of a file that holds several (a multi-body STEP, an assembly, a mesh of
        several closed shells): its 1-based number in the listing, its name, or ``"largest"``
        (the largest enclosed volume). Required when there are several.
    closed : bool
        Refuse a mesh that is not watertight after repair (the design run: its mass and its
        indenter-room check need a closed surface). Otherwise such a mesh is read with a warning
        and an estimated centre of mass (enough for contact candidates).

    Returns
    -------
    Part

    Raises
    ------
    InputError
        Missing or empty file, unknown format, unreadable content, NaN coordinates, zero-area
        faces only, an implausible size for the unit, a density for an open mesh or a cloud,
        several bodies and no ``body``, an open mesh with ``closed``, a STEP file whose unit
        cannot be read when ``units`` overrides it.
    MissingDependency
        STEP without cascadio, XLSX without openpyxl.

    Example
    -------
    >>> part = read_part("bracket.step", density_kg_m3=2700.0)  # doctest: +SKIP
    >>> part.mass_kg, part.com_input_m  # doctest: +SKIP
    """
    p = Path(path)
    suffix = _check_part_file(p)
    warnings: list[str] = []
    units_name, scale = _file_units(p, suffix, units, warnings)
    geometry, normals_in = _load_geometry(p, suffix, scale, body, warnings)
    reading = _Reading(p, units_name, scale, pose.up, pose.rotation_deg, _com_input(pose.com_mm),
                       mass_kg, density_kg_m3, density_label, warnings)  # fmt: skip
    if isinstance(geometry, trimesh.Trimesh):
        # split_bodies merged its vertices (in the file's units)
        return _mesh_part(geometry, reading, closed=closed, merged=True)
    return _cloud_part(np.asarray(geometry, dtype=float), normals_in, reading)


@dataclass(frozen=True, eq=False)
class _Reading:
    """What posing a part needs besides its geometry: the file, its unit, the pose and mass
    inputs of :func:`read_part`, and the warnings collected so far (extended in place)."""

    p: Path
    units_name: str
    scale: float
    up: str
    rotation_deg: Sequence[float] | None
    com_given: np.ndarray | None
    mass_kg: float | None
    density_kg_m3: float | None
    density_label: str
    warnings: list[str]


def _check_part_file(p: Path) -> str:
    """The part file's lower-case suffix, after checking it exists, is a non-empty file and has
    a known format."""
    if not p.exists():
        raise InputError(f"{p} does not exist")
    if not p.is_file():
        raise InputError(f"{p} is not a file")
    if p.stat().st_size == 0:
        raise InputError(f"{p} is empty")
    suffix = p.suffix.lower()
    if suffix not in MESH_SUFFIXES + STEP_SUFFIXES + CLOUD_SUFFIXES:
        raise InputError(
            f"{p}: unknown part format {suffix or '(no suffix)'!r}; give a mesh "
            f"({', '.join(MESH_SUFFIXES)}), STEP ({', '.join(STEP_SUFFIXES)}) or point cloud "
            f"({', '.join(CLOUD_SUFFIXES)})"
        )
    return suffix


def _file_units(p: Path, suffix: str, units: str | None, warnings: list[str]) -> tuple[str, float]:
    """The unit the file is read in and its size in metres: ``units``, else the format's
    (mm; metres for glTF; a STEP file's own, see :func:`_step_units`)."""
    if suffix in STEP_SUFFIXES:
        return _step_units(p, units, warnings)
    units_name = units if units is not None else ("m" if suffix in (".glb", ".gltf") else "mm")
    return units_name, unit_scale(units_name)


def _load_geometry(
    p: Path, suffix: str, scale: float, body: int | str | None, warnings: list[str]
) -> tuple[trimesh.Trimesh | np.ndarray, np.ndarray | None]:
    """The file's mesh (the chosen body) or cloud points, and the cloud's normals if it has
    them; extends ``warnings``."""
    if suffix in CLOUD_SUFFIXES:
        table = _read_cloud_table(p)
        normals_in = unit_normals(table[:, 3:], str(p)) if table.shape[1] == 6 else None
        return table[:, :3], normals_in
    geometry = _load_mesh_file(p)
    if isinstance(geometry, np.ndarray):
        return geometry, None
    _require_finite_vertices(geometry, p)
    bodies = split_bodies(geometry, p.stem)
    metres = scale  # the loaded mesh's unit (cascadio's metres × any override)
    chosen = choose_body(bodies, body, source=str(p), metres_per_unit=metres)
    if len(bodies) > 1:
        number = bodies.index(chosen) + 1
        warnings.append(
            f"{p.name} holds {len(bodies)} bodies; read body {number} {chosen.describe(metres)}"
        )
    return chosen.mesh, None


def mesh_part(
    mesh: trimesh.Trimesh,
    *,
    units: str = "mm",
    pose: PartPose = PartPose(),
    mass_kg: float | None = None,
    density_kg_m3: float | None = None,
    source: str = "mesh",
) -> Part:
    """Pose a mesh already in memory, as :func:`read_part` poses a mesh file.

    ``mesh`` is in ``units`` and is not modified; the other parameters are those of
    :func:`read_part`.
    """
    reading = _Reading(
        p=Path(source),
        units_name=units,
        scale=unit_scale(units),
        up=pose.up,
        rotation_deg=pose.rotation_deg,
        com_given=_com_input(pose.com_mm),
        mass_kg=mass_kg,
        density_kg_m3=density_kg_m3,
        density_label="density",
        warnings=[],
    )
    return _mesh_part(
        trimesh.Trimesh(np.asarray(mesh.vertices), np.asarray(mesh.faces), process=False),
        reading,
    )


def _mass_and_pose(
    com: np.ndarray, volume_m3: float | None, r: _Reading
) -> tuple[float | None, str, float | None, np.ndarray]:
    """Mass (kg), its source, density (kg/m³) and the 4 × 4 pose transform; extends warnings."""
    mass, mass_source, rho, mass_warnings = resolve_mass(
        volume_m3=volume_m3,
        mass_kg=r.mass_kg,
        density_kg_m3=r.density_kg_m3,
        density_label=r.density_label,
        source=r.p.name,
    )
    r.warnings.extend(mass_warnings)
    return mass, mass_source, rho, pose_transform(com, up=r.up, rotation_deg=r.rotation_deg)


def _mesh_part(
    mesh: trimesh.Trimesh, r: _Reading, *, closed: bool = False, merged: bool = False
) -> Part:
    """Scale, repair, check and pose a mesh in the file's units (``r.units_name``)."""
    p, warnings = r.p, r.warnings
    v = np.asarray(mesh.vertices, dtype=float)
    if not np.isfinite(v).all():
        bad = int(np.flatnonzero(~np.isfinite(v).all(axis=1))[0])
        raise InputError(f"{p}: vertex {bad + 1} has a NaN or infinite coordinate")
    mesh = trimesh.Trimesh(v * r.scale, np.asarray(mesh.faces), process=False)
    repair = repair_mesh(mesh, merged=merged)
    if len(mesh.faces) == 0:
        raise InputError(f"{p}: every face has zero area; the file describes no surface")
    _check_size(np.asarray(mesh.vertices), p, r.units_name)
    watertight = repair.watertight
    if repair.changed:
        warnings.append(f"{p.name} was repaired: {repair.describe()}")
    if not watertight and closed:
        _refuse_open(p, repair.open_holes)
    volume = float(mesh.volume) if watertight else None
    com, com_source = _mesh_com(mesh, watertight, r)
    mass, mass_source, rho, T = _mass_and_pose(com, volume, r)
    inertia = None
    if watertight and com_source != "given" and mass is not None:
        # about the centre of mass, turned into the part frame (R I Rᵀ): the mass properties of
        # the mesh as read, not recomputed on a posed copy (2 s of a 5·10⁵-face part)
        unit = mesh.mass_properties  # density 1: mass = volume
        R = T[:3, :3]
        inertia = R @ np.asarray(unit.inertia) @ R.T * (mass / unit.mass)
    posed = mesh  # this function's own copy of the file's mesh: posed in place
    posed.apply_transform(T)
    return Part(
        source=str(p),
        mesh=posed,
        com_input_m=com,
        transform=T,
        mass_kg=mass,
        mass_source=mass_source,
        volume_m3=volume,
        density_kg_m3=rho,
        inertia_kg_m2=inertia,
        com_source=com_source,
        input_units=r.units_name,
        watertight=watertight,
        warnings=tuple(warnings),
    )


def _refuse_open(p: Path, holes: Sequence[int]) -> None:
    """Raise the design run's refusal of a mesh that is still open after repair."""
    where = (
        (
            f"a hole of {holes[0]} edges"
            if len(holes) == 1
            else f"{len(holes)} holes of {', '.join(map(str, holes[:5]))}"
            f"{', …' if len(holes) > 5 else ''} edges"
        )
        if holes
        else "faces wound inconsistently or edges shared by more than two faces"
    )
    raise InputError(
        f"{p} is not a closed surface after repair: {where}; its mass and the indenter-room "
        "check need a watertight mesh — close it in the CAD tool and export the solid "
        f"(kcdesign fills only holes of up to {MAX_FILLED_HOLE_EDGES} edges)",
        parameter="[part] file",
    )


def _mesh_com(mesh: trimesh.Trimesh, watertight: bool, r: _Reading) -> tuple[np.ndarray, str]:
    """The centre of mass (input frame, m) and where it comes from; extends the warnings."""
    if r.com_given is not None:
        return r.com_given, "given"
    if watertight:
        return np.asarray(mesh.center_mass, dtype=float), "mesh volume"
    w = mesh.area_faces
    r.warnings.append(
        f"{r.p.name} is not watertight, so its centre of mass is undefined; using the "
        "area-weighted centre of its surface — give --com (or [part] com_mm) or repair "
        "the mesh"
    )
    return (mesh.triangles_center * w[:, None]).sum(axis=0) / w.sum(), "surface area estimate"


def _cloud_part(points: np.ndarray, normals_in: np.ndarray | None, r: _Reading) -> Part:
    """Scale, check and pose a point cloud; its normals from the file or by PCA."""
    p, warnings, units_name, com_given = r.p, r.warnings, r.units_name, r.com_given
    if not np.isfinite(points).all():
        bad = int(np.flatnonzero(~np.isfinite(points).all(axis=1))[0])
        raise InputError(f"{p}: point {bad + 1} has a NaN or infinite coordinate")
    pts = points * r.scale
    _check_size(pts, p, units_name)
    if com_given is not None:
        com, com_source = com_given, "given"
    else:
        com, com_source = pts.mean(axis=0), "point centroid"
        warnings.append(
            f"{p.name} is a point cloud, so its centre of mass is estimated as the centroid of "
            "its points (exact only for uniform sampling of a symmetric part); give --com "
            "(or [part] com_mm)"
        )
    mass, mass_source, _, T = _mass_and_pose(com, None, r)
    posed = pts @ T[:3, :3].T + T[:3, 3]
    if normals_in is not None:
        normals = normals_in @ T[:3, :3].T
        reliable = np.ones(len(posed), dtype=bool)
        source = "file"
    else:
        est = estimate_normals(posed)
        normals, reliable, source = est.normals, est.reliable, "pca"
        thin = float(np.ptp(posed, axis=0).min())
        if thin < THIN_PART_SPACINGS * est.spacing_m:
            warnings.append(
                f"{p.name} is {thin * 1e3:.3g} mm thin, only {thin / est.spacing_m:.1f} point "
                "spacings: PCA normals of its side faces are not reliable (errors of 7–21° on a "
                "0.7 mm plate); give a mesh (STL, STEP) or a cloud with normals"
            )
        if est.n_unreliable:
            warnings.append(
                f"{est.n_unreliable} of {len(posed)} PCA normals sit on creases or "
                "ill-conditioned neighbourhoods and are left out of the candidates"
            )
    return Part(
        source=str(p),
        mesh=None,
        com_input_m=com,
        transform=T,
        mass_kg=mass,
        mass_source=mass_source,
        com_source=com_source,
        points_m=posed,
        normals=normals,
        normals_reliable=reliable,
        normals_source=source,
        input_units=units_name,
        watertight=False,
        warnings=tuple(warnings),
    )
