"""The accuracy analysis of one coupling: a contacts table in, one :class:`AccuracyResult` out.

Rigid contacts (roles ``side`` and ``bottom``) give the constraint check (S16), the tolerance
sensitivity (S17) and the thermal motion (S18); all seven contacts give the stiffness, the error
motions under loads and the modes (S19); the suspended contacts' tangential springs give the
repeatability over the placement Monte-Carlo (:mod:`kcdesign.accuracy.repeatability`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from kcdesign.accuracy.constraint import ConstraintCheck, check_constraint
from kcdesign.accuracy.repeatability import ReleaseErrors, Repeatability, analyse_repeatability
from kcdesign.accuracy.sensitivity import ToleranceSensitivity, analyse_tolerances
from kcdesign.accuracy.stiffness import (
    ErrorMotion,
    Modes,
    coupling_stiffness,
    error_motion,
    mass_matrix,
    natural_modes,
    wrench_of_force,
)
from kcdesign.accuracy.thermal import ThermalResult, analyse_thermal
from kcdesign.constants import STANDARD_GRAVITY
from kcdesign.contact.stiffness import (
    normal_contact_stiffness,
    series_stiffness,
    tangential_contact_stiffness,
)
from kcdesign.errors import InputError, require_finite
from kcdesign.geometry.contacts import ContactTable
from kcdesign.materials import Material, get_material

#: Tilt of the carrier for the "gravity tilt" load case, degrees.
TILT_DEG = 1.0
#: Change of the nesting force for its load case (fraction of F_n).
NESTING_FORCE_CHANGE = 0.1


@dataclass(frozen=True)
class ContactStiffness:
    """Normal and tangential stiffness of each contact and where each number comes from.

    Attributes
    ----------
    k_normal_n_per_m, k_tangential_n_per_m : (m,) float, N/m
    normal_source, tangential_source : tuple of str
        ``"hertz 2E*a"``, ``"hertz 2E*a + mount in series"``, ``"table"``, ``"nesting spring"``
        … per contact.
    suspended : (m,) bool
        The tangential stiffness is a suspension's (it carries residual spring forces).
    """

    k_normal_n_per_m: np.ndarray
    k_tangential_n_per_m: np.ndarray
    normal_source: tuple[str, ...]
    tangential_source: tuple[str, ...]
    suspended: np.ndarray

    def rows(self, names: tuple[str, ...], roles: tuple[str, ...]) -> list[dict[str, Any]]:
        return [
            {
                "name": names[i],
                "role": roles[i],
                "k_normal_n_per_m": float(self.k_normal_n_per_m[i]),
                "k_tangential_n_per_m": float(self.k_tangential_n_per_m[i]),
                "normal_source": self.normal_source[i],
                "tangential_source": self.tangential_source[i],
            }
            for i in range(len(names))
        ]


def contact_stiffnesses(
    table: ContactTable,
    *,
    indenter_material: str | Material,
    part_material: str | Material,
    mount_normal_n_per_m: Any | None = None,
    mount_tangential_n_per_m: Any | None = None,
) -> ContactStiffness:
    """Each contact's stiffness: Hertz / Mindlin at its preload in series with its mount (S19).

    The table's ``k_normal_n_per_m`` / ``k_tangential_n_per_m`` columns, where given, replace
    the computed values. The nesting contact's normal stiffness is its mount's (its preload
    spring; 0 — a constant force — when no mount is given).

    Parameters
    ----------
    table : ContactTable
        With roles, and ``indenter_radius_mm`` and ``force_n`` unless both stiffness columns
        are given.
    indenter_material, part_material : str or Material
    mount_normal_n_per_m, mount_tangential_n_per_m : (m,) float, optional, N/m
        The mount of each contact (leaf spring, platform unit, nesting spring) along the normal
        and in the tangent plane; ``inf`` a rigid mount. Default: rigid.

    Raises
    ------
    InputError
        A contact whose stiffness cannot be computed (no radius or force) and is not given.
    """
    m = len(table)
    roles = table.roles or ("side",) * m
    ind = get_material(indenter_material, what="--indenter")
    part = get_material(part_material, what="--part-material")
    mn = np.full(m, math.inf) if mount_normal_n_per_m is None else np.asarray(mount_normal_n_per_m)
    mt = (
        np.full(m, math.inf)
        if mount_tangential_n_per_m is None
        else np.asarray(mount_tangential_n_per_m, dtype=float)
    )
    kn, kt, ns, ts = np.zeros(m), np.zeros(m), [], []
    for i in range(m):
        given_n = table.k_normal_n_per_m is not None
        given_t = table.k_tangential_n_per_m is not None
        needs_hertz = not (given_n and given_t)
        hertz_n = hertz_t = math.nan
        if needs_hertz:
            hertz_n, hertz_t = _hertz(table, i, ind, part)
        if given_n:
            kn[i], src_n = table.k_normal_n_per_m[i], "table"
            if kn[i] == 0.0 and roles[i] != "nesting":
                raise InputError(
                    f"contact {table.names[i]} (line {_line(table, i)}): k_normal_n_per_m must "
                    f"be positive for a rigid ({roles[i]}) contact, got 0"
                )
        elif roles[i] == "nesting":
            if mn[i] == math.inf:
                kn[i], src_n = 0.0, "constant force (no nesting spring given)"
            else:
                kn[i] = series_stiffness(hertz_n, float(mn[i]))
                src_n = "hertz 2E*a in series with the nesting spring"
        else:
            kn[i] = series_stiffness(hertz_n, float(mn[i]))
            src_n = "hertz 2E*a" + ("" if mn[i] == math.inf else " in series with the mount")
        if given_t:
            kt[i], src_t = table.k_tangential_n_per_m[i], "table"
        else:
            kt[i] = series_stiffness(hertz_t, float(mt[i]))
            src_t = "mindlin 8G*a" + ("" if mt[i] == math.inf else " in series with the mount")
        ns.append(src_n)
        ts.append(src_t)
    suspended = (mt < math.inf) | (table.k_tangential_n_per_m is not None)
    return ContactStiffness(kn, kt, tuple(ns), tuple(ts), np.asarray(suspended, dtype=bool))


def _line(table: ContactTable, i: int) -> str:
    return str(table.lines[i]) if table.lines else "?"


def _hertz(table: ContactTable, i: int, ind: Material, part: Material) -> tuple[float, float]:
    name = table.names[i]
    r = None if table.indenter_radius_m is None else table.indenter_radius_m[i]
    f = None if table.force_n is None else table.force_n[i]
    if r is None or f is None or not r > 0 or not f > 0:
        raise InputError(
            f"contact {name}: its stiffness needs a positive indenter_radius_mm and force_n "
            "(Hertz at the preload); give them, or the columns k_normal_n_per_m and "
            "k_tangential_n_per_m"
        )
    args = (float(f), float(r), ind.youngs_modulus_pa, ind.poisson_ratio)
    args += (part.youngs_modulus_pa, part.poisson_ratio)
    return normal_contact_stiffness(*args), tangential_contact_stiffness(*args)


@dataclass(frozen=True)
class AccuracyResult:
    """Everything the accuracy analysis found; ``to_dict`` is ``--json`` and result.json's
    ``accuracy``.

    Attributes
    ----------
    names, roles : tuple of str
    points_m, normals : (m, 3) float
        All contacts (reference point = the table's origin).
    constraint : ConstraintCheck
        Of the rigid contacts (S16).
    tolerances : ToleranceSensitivity or None
        None when the part has free motions (S17).
    thermal : ThermalResult or None
        None when the part has free motions (S18).
    contact_stiffness : ContactStiffness
    stiffness : (6, 6) float
        K at the reference point (S19).
    loads : tuple of ErrorMotion
    modes : Modes or None
        None without a mass.
    repeatability : Repeatability or None
    point_m : (3,) float, m
    mass_kg : float or None
    notes : tuple of str
    """

    names: tuple[str, ...]
    roles: tuple[str, ...]
    points_m: np.ndarray
    normals: np.ndarray
    constraint: ConstraintCheck
    tolerances: ToleranceSensitivity | None
    thermal: ThermalResult | None
    contact_stiffness: ContactStiffness
    stiffness: np.ndarray
    loads: tuple[ErrorMotion, ...]
    modes: Modes | None
    repeatability: Repeatability | None
    point_m: np.ndarray
    mass_kg: float | None
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def rigid(self) -> np.ndarray:
        return np.array([i for i, r in enumerate(self.roles) if r != "nesting"], dtype=int)

    def to_dict(self) -> dict[str, Any]:
        tol = self.tolerances
        th = self.thermal
        return {
            "rank": self.constraint.rank,
            "free_motions": [m.description for m in self.constraint.free_motions],
            "constraint": self.constraint.to_dict(),
            "pose_sd": None if tol is None else tol.to_dict()["pose_sd"],
            "tolerances": None if tol is None else tol.to_dict(),
            "thermal": None if th is None else th.to_dict(),
            "stiffness_si": self.stiffness.tolist(),
            "stiffness_units": ["N/m", "N/rad", "N*m/m", "N*m/rad"],
            "stiffness_order": ["x", "y", "z", "rx", "ry", "rz"],
            "contact_stiffness": self.contact_stiffness.rows(self.names, self.roles),
            "loads": [m.to_dict() for m in self.loads],
            "modes_hz": None if self.modes is None else self.modes.frequencies_hz.tolist(),
            "modes": None if self.modes is None else self.modes.to_dict(),
            "repeatability": None if self.repeatability is None else self.repeatability.to_dict(),
            "point_mm": (self.point_m * 1e3).tolist(),
            "mass_kg": self.mass_kg,
            "contacts": [
                {
                    "name": self.names[i],
                    "role": self.roles[i],
                    "position_mm": (self.points_m[i] * 1e3).tolist(),
                    "normal": self.normals[i].tolist(),
                }
                for i in range(len(self.names))
            ],
            "notes": list(self.notes),
        }


@dataclass(frozen=True)
class AccuracyOptions:
    """What :func:`analyse_accuracy` is asked besides the contacts (SI).

    Attributes
    ----------
    part_material, carrier_material, indenter_material : str or Material
        The part, the carrier that holds the rigid contacts, and the indenters.
    delta_t_k : float, K
        Uniform temperature change (0: no thermal motion, CTEs not needed).
    position_sd_m : float, m
        σ of every rigid contact's position along its normal (S17).
    size_error_m : float, m
        Part size error (oversize positive) for the pose change it causes.
    point_m : (3,) float, optional, m
        A point of the part whose error matters (default: the centre of mass ``com_m``).
    mass_kg : float, optional
        Mass of part and carrier for the modes and the gravity / acceleration load cases.
    com_m : (3,) float, m
        Centre of mass relative to the reference point.
    inertia_kg_m2 : (3, 3) float, optional
        Inertia tensor about the centre of mass (default: a point mass, with a note).
    length_scale_m : float, optional, m
        Part size for the conditioning (default: the largest contact distance from the origin).
    mount_normal_n_per_m, mount_tangential_n_per_m : (m,) float, optional, N/m
        The suspension under each contact (see :func:`contact_stiffnesses`).
    release : ReleaseErrors, optional
        Release errors for the repeatability; computed when given and some contact is
        suspended (a mount's or the table's tangential stiffness).
    """

    part_material: str | Material = "silicon"
    carrier_material: str | Material = "aluminium"
    indenter_material: str | Material = "aluminium"
    delta_t_k: float = 1.0
    position_sd_m: float = 1e-6
    size_error_m: float = 0.0
    point_m: Any = None
    mass_kg: float | None = None
    com_m: Any = (0.0, 0.0, 0.0)
    inertia_kg_m2: Any | None = None
    length_scale_m: float | None = None
    mount_normal_n_per_m: Any | None = None
    mount_tangential_n_per_m: Any | None = None
    release: ReleaseErrors | None = None

    def checked(self) -> AccuracyOptions:
        """The options with their numbers validated (``InputError`` naming the flag)."""
        delta_t_k = require_finite(self.delta_t_k, "--delta-t-k")
        position_sd_m = require_finite(self.position_sd_m, "--position-sd-um", nonnegative=True)
        size_error_m = require_finite(self.size_error_m, "--size-error-um")
        com = _vector(self.com_m, "--com-mm")
        point = com if self.point_m is None else _vector(self.point_m, "--point-mm")
        mass = self.mass_kg
        if mass is not None:
            mass = require_finite(mass, "--mass-kg", positive=True)
        return dataclasses.replace(
            self,
            delta_t_k=delta_t_k,
            position_sd_m=position_sd_m,
            size_error_m=size_error_m,
            com_m=com,
            point_m=point,
            mass_kg=mass,
        )


def analyse_accuracy(table: ContactTable, options: AccuracyOptions | None = None) -> AccuracyResult:
    """Constraint, tolerances, temperature, stiffness, modes and repeatability (SPEC S16–S19).

    Parameters
    ----------
    table : ContactTable
        The coupling's contacts with roles (``kcdesign design``'s contacts.csv); the reference
        point is the table's origin.
    options : AccuracyOptions, optional
        Materials, ΔT, tolerances, the point of interest, mass, mounts, release errors
        (default: :class:`AccuracyOptions` ()).

    Returns
    -------
    AccuracyResult

    Raises
    ------
    InputError
        A table without roles, bad numbers, a material without CTE when ΔT ≠ 0.
    """
    if table.roles is None:
        raise InputError(
            "the accuracy analysis needs the contacts' roles (nesting/side/bottom): give the "
            "contacts.csv of kcdesign design or add a role column"
        )
    opts = (options or AccuracyOptions()).checked()
    p = table.points_m
    length_scale_m = _length_scale(table, opts)
    con, tol, thermal, notes = _rigid_contacts(table, opts, length_scale_m)
    stiff = contact_stiffnesses(
        table,
        indenter_material=opts.indenter_material,
        part_material=opts.part_material,
        mount_normal_n_per_m=opts.mount_normal_n_per_m,
        mount_tangential_n_per_m=opts.mount_tangential_n_per_m,
    )
    k = coupling_stiffness(p, table.normals, stiff.k_normal_n_per_m, stiff.k_tangential_n_per_m)
    k_ok = np.linalg.matrix_rank(k, tol=1e-12 * max(np.abs(k).max(), 1e-300)) == 6
    if not k_ok:
        notes.append(
            "the coupling's stiffness is singular: no error motions, modes or repeatability"
        )
    loads: list[ErrorMotion] = []
    modes: Modes | None = None
    if k_ok:
        loads = _load_cases(table, k, opts)
        modes = _modes(k, opts, length_scale_m, notes)
    rep = _repeatability(table, k, k_ok, stiff, opts, notes)
    return AccuracyResult(
        names=tuple(table.names),
        roles=tuple(table.roles),
        points_m=p,
        normals=table.normals,
        constraint=con,
        tolerances=tol,
        thermal=thermal,
        contact_stiffness=stiff,
        stiffness=k,
        loads=tuple(loads),
        modes=modes,
        repeatability=rep,
        point_m=opts.point_m,
        mass_kg=opts.mass_kg,
        notes=tuple(notes),
    )


def point_and_thermal(
    table: ContactTable, options: AccuracyOptions | None = None
) -> tuple[np.ndarray, ThermalResult | None]:
    """The point of interest (m) and the thermal result (S18) that :func:`analyse_accuracy`
    gives for the same table and options, without its stiffness work (which needs the mounts).

    Raises
    ------
    InputError
        Bad numbers in ``options`` (names the flag).
    """
    opts = (options or AccuracyOptions()).checked()
    _, _, thermal, _ = _rigid_contacts(table, opts, _length_scale(table, opts))
    return opts.point_m, thermal


def _length_scale(table: ContactTable, opts: AccuracyOptions) -> float:
    """The options' length scale, else the farthest contact from the reference point, m."""
    if opts.length_scale_m is not None:
        return opts.length_scale_m
    return float(np.max(np.linalg.norm(table.points_m, axis=1)))


def _rigid_contacts(
    table: ContactTable, opts: AccuracyOptions, length_scale_m: float
) -> tuple[ConstraintCheck, ToleranceSensitivity | None, ThermalResult | None, list[str]]:
    """S16–S18 on the six rigid contacts: constraint, tolerances, temperature (and notes)."""
    roles, names = table.roles or (), table.names
    p, n, rigid = table.points_m, table.normals, table.rigid
    notes: list[str] = []
    con = check_constraint(
        p[rigid], n[rigid], names=tuple(names[i] for i in rigid), length_scale_m=length_scale_m
    )
    tol = thermal = None
    if con.rank == 6 and len(rigid) == 6:
        g = con.matrix
        tol = analyse_tolerances(
            g,
            tuple(roles[i] for i in rigid),
            position_sd_m=opts.position_sd_m,
            size_error_m=opts.size_error_m,
            point_m=opts.point_m,
        )
        thermal = analyse_thermal(
            g,
            p[rigid],
            n[rigid],
            part_material=opts.part_material,
            carrier_material=opts.carrier_material,
            delta_t_k=opts.delta_t_k,
            point_m=opts.point_m,
        )
    elif con.rank == 6:
        notes.append(
            f"{len(rigid)} rigid contacts for 6 degrees of freedom: over-constrained; the "
            "tolerance and thermal analyses need exactly six"
        )
    else:
        notes.append(
            f"the rigid contacts constrain {con.rank} of 6 degrees of freedom; free: "
            + "; ".join(m.description for m in con.free_motions)
        )
    return con, tol, thermal, notes


def _load_cases(table: ContactTable, k: np.ndarray, opts: AccuracyOptions) -> list[ErrorMotion]:
    """Error motions δq = K⁻¹ w: gravity on a tilted carrier and 1 g along x (with a mass),
    and a change of the nesting force (S19)."""
    loads: list[ErrorMotion] = []
    com, point = opts.com_m, opts.point_m
    if opts.mass_kg is not None:
        weight = opts.mass_kg * STANDARD_GRAVITY
        tilt = math.sin(math.radians(TILT_DEG))
        loads += [
            error_motion(
                k,
                wrench_of_force([0.0, -weight * tilt, 0.0], com),
                name=f"gravity, carrier tilted {TILT_DEG:g} deg about x",
                point_m=point,
            ),
            error_motion(
                k,
                wrench_of_force([weight, 0.0, 0.0], com),
                name="acceleration 1 g along x",
                point_m=point,
            ),
        ]
    nesting = table.indices("nesting")
    if nesting.size and table.force_n is not None:
        j = int(nesting[0])
        f = -table.normals[j] * NESTING_FORCE_CHANGE * float(table.force_n[j])
        loads.append(
            error_motion(
                k,
                wrench_of_force(f, table.points_m[j]),
                name=f"nesting force +{NESTING_FORCE_CHANGE:.0%}",
                point_m=point,
            )
        )
    return loads


def _modes(
    k: np.ndarray, opts: AccuracyOptions, length_scale_m: float, notes: list[str]
) -> Modes | None:
    """Natural modes from the mass and inertia (a point mass, with a note, without inertia)."""
    if opts.mass_kg is None:
        return None
    inertia = None if opts.inertia_kg_m2 is None else np.asarray(opts.inertia_kg_m2, dtype=float)
    if inertia is None:
        notes.append("modes for a point mass (give --inertia-kg-mm2 for the rotations)")
    return natural_modes(k, mass_matrix(opts.mass_kg, opts.com_m, inertia), length_scale_m)


def _repeatability(
    table: ContactTable,
    k: np.ndarray,
    k_ok: bool,
    stiff: ContactStiffness,
    opts: AccuracyOptions,
    notes: list[str],
) -> Repeatability | None:
    """The placement Monte-Carlo's residual spring forces through K⁻¹ (when it applies)."""
    release, nesting = opts.release, table.indices("nesting")
    if release is not None and k_ok and nesting.size and stiff.suspended.any():
        s = stiff.suspended
        n = table.normals
        return analyse_repeatability(
            k,
            table.points_m[s],
            n[s],
            stiff.k_tangential_n_per_m[s],
            nesting_normal=n[int(nesting[0])],
            release=release,
            point_m=opts.point_m,
        )
    if release is not None:
        notes.append(
            "repeatability not computed: it needs a nesting contact and suspended contacts "
            "(the suspension's tangential stiffness, column k_tangential_n_per_m)"
        )
    return None


def _vector(v: Any, name: str) -> np.ndarray:
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.shape != (3,) or not np.isfinite(a).all():
        raise InputError(f"{name} needs three finite numbers X,Y,Z")
    return a
