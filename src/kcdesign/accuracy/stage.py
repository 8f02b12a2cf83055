"""Accuracy as a stage of the design run: the design's contacts and suspension in, one
:class:`AccuracyStudy` out (result.json's ``accuracy``, the report's "Accuracy" section).

The mounts of the contacts come from guideline one's suspension (stated as notes):

- side contacts: the cantilever leaf spring, compliant along the surface (its bending stiffness)
  and stiff along the normal (axially, ``E b t / L``: the normal runs along the leaf);
- bottom supports: one folded unit each, compliant in the plane (its stiffness) and axially
  stiff (``E b t / (4 L)``: four leaves in series, two per stage);
- the nesting contact: the same leaf tangentially; along its normal a constant force (the design
  sizes no nesting spring).

The release errors of the repeatability are the placement Monte-Carlo's (σ, offsets, seed).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from kcdesign.accuracy.analysis import (
    AccuracyOptions,
    AccuracyResult,
    ReleaseErrors,
    analyse_accuracy,
    point_and_thermal,
)
from kcdesign.accuracy.layout import (
    SENSITIVITY_TIE_RTOL,
    LayoutAccuracy,
    LayoutScoring,
    LeastSensitiveLayout,
    find_least_sensitive_layout,
    layout_accuracy,
)
from kcdesign.geometry.contacts import ContactTable
from kcdesign.materials import get_material

#: Placements of the repeatability Monte-Carlo in a design run.
REPEATABILITY_SAMPLES = 20_000

#: Leaves in series along the axis of one folded platform unit (two stages of two leaves).
FOLDED_UNIT_LEAVES = 4


def leaf_axial_stiffness(design: Any, leaves: int = 1) -> float:
    """Axial stiffness of ``leaves`` equal leaves in series, ``E b t / (leaves L)``, N/m.

    ``design`` is a :class:`~kcdesign.suspension.springs.LeafSpringDesign`.
    """
    e = design.material.youngs_modulus_pa
    return e * design.width_m * design.thickness_m / (leaves * design.length_m)


@dataclass(frozen=True)
class AccuracyStudy:
    """The accuracy of a design and of its least sensitive alternative layout.

    Attributes
    ----------
    analysis : AccuracyResult
        Of the design's seven contacts (the object ``kcdesign accuracy --json`` prints).
    chosen : LayoutAccuracy
        Sensitivity, Q and ε of the chosen side layout.
    least_sensitive : LeastSensitiveLayout
        The least sensitive nestable layout of the candidates with ε above the margin and room.
    """

    analysis: AccuracyResult
    chosen: LayoutAccuracy
    least_sensitive: LeastSensitiveLayout

    @property
    def layouts(self) -> list[tuple[str, LayoutAccuracy]]:
        """``[("chosen", …), ("least sensitive", …)]`` for the report."""
        out = [("chosen", self.chosen)]
        if self.least_sensitive.best is not None:
            out.append(("least sensitive", self.least_sensitive.best))
        return out

    def to_dict(self) -> dict[str, Any]:
        """``analysis.to_dict()`` plus ``layouts`` {``chosen``, ``least_sensitive``}."""
        d = self.analysis.to_dict()
        d["layouts"] = {
            "chosen": self.chosen.to_dict(),
            "least_sensitive": self.least_sensitive.to_dict(),
        }
        return d


@dataclass(frozen=True)
class DesignMounts:
    """Guideline one's suspension under the contacts, and the placement's release errors.

    Attributes
    ----------
    side_spring, bottom_spring : LeafSpringDesign or None
        Guideline one's springs (None: a rigid mount).
    placement : PlacementResult or None
        For the release errors of the repeatability (its σ, offsets and seed).
    """

    side_spring: Any | None = None
    bottom_spring: Any | None = None
    placement: Any | None = None

    def stiffness(self, roles: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
        """Normal and tangential mount stiffness per contact, N/m (inf: rigid; see the module)."""
        mount_n = np.full(len(roles), math.inf)
        mount_t = np.full(len(roles), math.inf)
        for i, role in enumerate(roles):
            spring = self.bottom_spring if role == "bottom" else self.side_spring
            if spring is None:
                continue
            mount_t[i] = spring.stiffness_n_per_m
            if role == "side":
                mount_n[i] = leaf_axial_stiffness(spring)
            elif role == "bottom":
                mount_n[i] = leaf_axial_stiffness(spring, FOLDED_UNIT_LEAVES)
        return mount_n, mount_t

    def release(self) -> ReleaseErrors | None:
        """The repeatability's release errors: the placement's, with
        :data:`REPEATABILITY_SAMPLES` placements."""
        pl = self.placement
        if pl is None:
            return None
        return ReleaseErrors(
            sigma_xy_m=pl.sigma_xy_m,
            sigma_theta_rad=pl.sigma_theta_rad,
            offset_m=pl.offset_m,
            offset_rad=pl.offset_rad,
            samples=REPEATABILITY_SAMPLES,
            seed=pl.seed,
        )


@dataclass(frozen=True)
class LayoutSearch:
    """Where the least sensitive side layout is looked for, and how the chosen one is named.

    Attributes
    ----------
    candidate_points_m, candidate_normals : (n, 3) float
        The side candidates.
    margin, torque_length_m : float
        The layout search's ε margin and L_ref (m).
    body : IndenterBody, optional
        For the room check of the alternative layout.
    mesh : trimesh.Trimesh, optional
        The posed part (part frame, m): the alternative layout's indenters must also clear the
        part itself (S15), as the design's do; without it only body against body is checked.
    chosen_indices : sequence of int, optional
        Candidate rows of the table's side contacts (nesting first, then the side ones), so the
        chosen layout is named as the search names its sets.
    """

    candidate_points_m: Any
    candidate_normals: Any
    margin: float
    torque_length_m: float
    body: Any = None
    chosen_indices: Any = None
    mesh: Any = None


def study_accuracy(
    table: ContactTable,
    options: AccuracyOptions,
    *,
    mounts: DesignMounts,
    search: LayoutSearch,
    least_sensitive: LeastSensitiveLayout | None = None,
) -> AccuracyStudy:
    """The accuracy stage of a design run (see the module for the mounts).

    Parameters
    ----------
    table : ContactTable
        The design's seven contacts (its contacts.csv), reference point the centre of mass.
    options : AccuracyOptions
        Materials (library keys; the carrier is the suspension's material), the mass and
        inertia of part plus carrier, ΔT, tolerances and the point of interest; its mounts and
        release errors are set here from ``mounts``.
    mounts : DesignMounts
        Guideline one's springs and the placement.
    search : LayoutSearch
        The side candidates and the search's margin, for the least sensitive layout.
    least_sensitive : LeastSensitiveLayout, optional
        That layout, when already found by :func:`least_sensitive_for_design` with the same
        table, options and search (a design run finds it beside guideline one, whose mounts it
        does not need); None: found here.
    """
    options, notes_before = _without_missing_cte(options)
    mount_n, mount_t = mounts.stiffness(table.roles or ())
    analysis = analyse_accuracy(
        table,
        dataclasses.replace(
            options,
            mount_normal_n_per_m=mount_n,
            mount_tangential_n_per_m=mount_t if np.isfinite(mount_t).any() else None,
            release=mounts.release(),
        ),
    )
    notes = notes_before + list(analysis.notes)
    if mounts.side_spring is not None or mounts.bottom_spring is not None:
        notes.append(
            "mounts from guideline one: side leaf springs (bending along the surface, axial "
            "E b t / L along the normal), folded platform units (in-plane stiffness, axial "
            "E b t / (4 L)); the nesting contact pushes with a constant force"
        )
    analysis = _with_notes(analysis, notes)
    scoring = _scoring(analysis.point_m, analysis.thermal, options.position_sd_m, search)
    if least_sensitive is None:
        least_sensitive = _least_sensitive(table, scoring, search)
    chosen, best = _compare_layouts(table, scoring, search, least_sensitive)
    return AccuracyStudy(analysis=analysis, chosen=chosen, least_sensitive=best)


def _without_missing_cte(options: AccuracyOptions) -> tuple[AccuracyOptions, list[str]]:
    """ΔT set to 0, with a note, when the part's or carrier's material has no CTE."""
    missing = [
        m.key
        for m in (get_material(options.part_material), get_material(options.carrier_material))
        if m.cte_per_k is None
    ]
    if not missing or options.delta_t_k == 0.0:
        return options, []
    note = (
        f"no thermal expansion coefficient (cte_per_k) for {', '.join(missing)} in the "
        "materials library: the temperature analysis is left out"
    )
    return dataclasses.replace(options, delta_t_k=0.0), [note]


def least_sensitive_for_design(
    table: ContactTable, options: AccuracyOptions, search: LayoutSearch
) -> LeastSensitiveLayout:
    """The least sensitive side layout (S19) that :func:`study_accuracy` finds for the same
    table, options and search.

    It needs no mounts: only the candidates, the supports, the point of interest and the CTE
    mismatch. So a design run finds it in a second process while guideline one sizes the
    springs (:mod:`kcdesign.pipeline.concurrent`), and passes it to :func:`study_accuracy`.
    """
    options, _ = _without_missing_cte(options)
    point, thermal = point_and_thermal(table, options)
    return _least_sensitive(table, _scoring(point, thermal, options.position_sd_m, search), search)


def _scoring(
    point_m: np.ndarray, thermal: Any, position_sd_m: float, search: LayoutSearch
) -> LayoutScoring:
    """How side layouts are scored: the point of interest, σ, the CTE mismatch (0 without a
    thermal result or without both CTEs), the search's L_ref."""
    mismatch = 0.0
    if thermal is not None and math.isfinite(thermal.mismatch_per_k):
        mismatch = thermal.mismatch_per_k
    return LayoutScoring(point_m, position_sd_m, mismatch, search.torque_length_m)


def _least_sensitive(
    table: ContactTable, scoring: LayoutScoring, search: LayoutSearch
) -> LeastSensitiveLayout:
    """The search over the side candidates, on the table's supports."""
    return find_least_sensitive_layout(
        search.candidate_points_m,
        search.candidate_normals,
        table.points_m[table.indices("bottom")],
        scoring=scoring,
        margin=search.margin,
        body=search.body,
        mesh=search.mesh,
    )


def _compare_layouts(
    table: ContactTable,
    scoring: LayoutScoring,
    search: LayoutSearch,
    best: LeastSensitiveLayout,
) -> tuple[LayoutAccuracy, LeastSensitiveLayout]:
    """The chosen side layout's sensitivity, Q and ε, and the least sensitive alternative."""
    nest = table.indices("nesting")
    side = [*nest, *table.indices("side")]
    bottom = table.points_m[table.indices("bottom")]
    chosen_indices = side if search.chosen_indices is None else search.chosen_indices
    chosen = layout_accuracy(
        table.points_m[side],
        table.normals[side],
        0,
        bottom,
        indices=tuple(int(i) for i in chosen_indices),
        scoring=scoring,
    )
    alt = best.best
    if (
        alt is not None
        and chosen.rotation_per_size_error
        <= alt.rotation_per_size_error * (1 + SENSITIVITY_TIE_RTOL) + 1e-12
        and chosen.min_restoring_moment_m >= alt.min_restoring_moment_m
        and chosen.epsilon > search.margin
    ):  # the search's shortlist compares at most MAX_TIES ties; the chosen set may beat them
        best = dataclasses.replace(
            best, best=chosen, message="the chosen layout is among the least sensitive"
        )
    return chosen, best


def _with_notes(result: AccuracyResult, notes: list[str]) -> AccuracyResult:
    return dataclasses.replace(result, notes=tuple(notes))
