"""``run_design``: every stage of the method on a spec, in order, into one :class:`DesignResult`.

Stages, in the order of the method (each a function of the spec and the results before it):

1. **part** — read and pose the part (:mod:`kcdesign.geometry`);
2. **candidates** — side and bottom contact candidates;
3. **layout** — bottom supports, the side layout with room for the indenters, the nesting
   contact and reactions, and the indenter sized for the largest contact force, iterated until
   radius and forces agree (:func:`kcdesign.layout.coupled.solve_contacts`);
4. **guideline one** — release offsets, strokes, leaf springs, slip; when no suspension exists
   and the spec fixes no carrier, the smallest carrier mass is added and the layout's forces
   recomputed with it (:func:`kcdesign.pipeline.stages.design_guideline_one`);
5. **stability** — wrench hulls with friction and disturbance capacities
   (:func:`kcdesign.stability.check_grasp`);
6. **wear** — the Monte-Carlo against a V-groove and the outgassing load
   (:func:`kcdesign.wear.study_wear`);
7. **accuracy** — exact constraint, tolerances, temperature, stiffness, modes, repeatability
   and the least sensitive layout (:func:`kcdesign.pipeline.stages.accuracy_stage`).

Stability and the accuracy stage's least sensitive layout need no springs: where a second
process may be forked they run in one beside guideline one, wear and seating (:func:`_beside`),
with the same bits as in this order.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from kcdesign.accuracy.layout import LeastSensitiveLayout
from kcdesign.accuracy.stage import AccuracyStudy
from kcdesign.errors import InfeasibleDesign
from kcdesign.geometry import Candidates, Part
from kcdesign.layout.coupled import ContactDesign
from kcdesign.layout.freedom import detect_free_rotation
from kcdesign.materials import Material
from kcdesign.pipeline import checks as _checks
from kcdesign.pipeline import concurrent
from kcdesign.pipeline.hints import spec_key_hints
from kcdesign.pipeline.options import DesignOptions
from kcdesign.pipeline.result import CarrierStudy, DesignResult, GuidelineOneResult, contact_list
from kcdesign.pipeline.stages import (
    SearchProgress,
    accuracy_stage,
    adopt_release_offsets,
    candidates_from_spec,
    design_layout,
    exposed_areas,
    guideline_one_stage,
    least_sensitive_stage,
    part_from_spec,
    placement_stage,
    seating_stage,
    stability_stage,
    study_wear_from_spec,
    wear_with_microslip,
)
from kcdesign.spec import DesignSpec
from kcdesign.stability import StabilityResult
from kcdesign.wear.stage import WearStudy

#: ``progress(stage, seconds)``, called after each stage of :func:`run_design` (the layout
#: search's own callback type is :data:`kcdesign.layout.search.Progress`).
StageProgress = Callable[[str, float], None]


def _carrier_studies(
    spec: DesignSpec, part, contacts: ContactDesign, g1: GuidelineOneResult, added: float
) -> tuple[CarrierStudy, ...]:
    """The suspension without a carrier, with the design's and with the reference's."""
    reference = [spec.reference.carrier_kg] if spec.reference.carrier_kg is not None else []
    return tuple(
        CarrierStudy(
            m,
            g1.suspension
            if m == added
            else guideline_one_stage(
                spec, part, contacts, added_mass_kg=m, placement=g1.placement
            ).suspension,
        )
        for m in sorted({0.0, added, *reference})
    )


#: ``stage(name, fn)``: run one stage, time it and report it (:func:`run_design`'s closure).
_Stage = Callable[[str, Callable[[], Any]], Any]


def _spec_worded(stage_result: Any) -> Any:
    """A part or candidates result whose warnings name spec keys, not the sub-commands' flags
    (result.json's ``part`` and ``candidates`` carry them; the same object when none does)."""
    words = tuple(spec_key_hints(w) for w in stage_result.warnings)
    if words == tuple(stage_result.warnings):
        return stage_result
    return dataclasses.replace(stage_result, warnings=words)


def _geometry(
    spec: DesignSpec, stage: _Stage, geometry: tuple[Part, Candidates] | None
) -> tuple[Part, Candidates, list[str]]:
    """Stages 1–2 (or the given ``geometry``): the part, its candidates, their warnings.

    Raises
    ------
    InfeasibleDesign
        Fewer than four side or three bottom candidates.
    """
    if geometry is not None:
        part, candidates = geometry
    else:
        part = stage("part", lambda: part_from_spec(spec.part, spec))
        candidates = stage("candidates", lambda: candidates_from_spec(part, spec.candidates))
    part, candidates = _spec_worded(part), _spec_worded(candidates)
    if candidates.n_side < 4 or candidates.n_bottom < 3:
        raise InfeasibleDesign(
            f"candidates stage: {candidates.n_side} side and {candidates.n_bottom} bottom "
            "candidates; four side and three bottom ones are needed (lower [candidates] "
            "spacing_mm or edge_clearance_mm, or choose another contact_height_mm)"
        )
    warnings = [*part.warnings, *candidates.warnings]
    if spec.layout.allow_free_rotation:
        free = detect_free_rotation(candidates.side_points_m, candidates.side_normals)
        if free.free:
            warnings.append(
                "The rotation about z is left free, as [layout] allow_free_rotation allows: the "
                "side contacts restrain x and y only"
            )
    return part, candidates, warnings


#: What a run computes beside guideline one: the stability check and the least sensitive
#: layout, each with its wall seconds (:func:`_beside`).
_Beside = tuple[StabilityResult, float, LeastSensitiveLayout, float]


def _beside(
    spec: DesignSpec, geometry: tuple[Part, Candidates], contacts: ContactDesign, total: float
) -> concurrent.Pending[_Beside]:
    """Stability and the least sensitive layout for these contacts, started in a second
    process where one may be forked (:mod:`kcdesign.pipeline.concurrent`), else run here when
    the caller collects them (after seating).

    Neither needs guideline one (no springs, no release offsets), so a child runs them while it
    does.
    """
    part, candidates = geometry

    def work() -> _Beside:
        t0 = time.perf_counter()
        stab = stability_stage(spec, contacts, total)
        t1 = time.perf_counter()
        least = least_sensitive_stage(
            spec, part, candidates, contacts, contact_list(contacts), total
        )
        return stab, t1 - t0, least, time.perf_counter() - t1

    return concurrent.start(work)


def _layout_and_guideline_one(
    spec: DesignSpec,
    geometry: tuple[Part, Candidates],
    material: Material,
    stage: _Stage,
    warnings: list[str],
    search_progress: SearchProgress | None,
) -> tuple[DesignSpec, ContactDesign, GuidelineOneResult, float, concurrent.Pending[_Beside]]:
    """Stages 3–4: the layout and guideline one at the spec's carrier mass; when no suspension
    exists and the spec fixes no carrier, both again with the smallest carrier that makes one.

    Returns the spec as used (release offsets adopted), the contacts, guideline one, the added
    mass (kg) and the stability and least sensitive layout of these contacts (:func:`_beside`:
    started before guideline one, pending; the caller collects or cancels it).
    """
    part, candidates = geometry
    part_mass = float(part.mass_kg)
    given = spec.suspension.added_mass_kg
    added = 0.0 if given is None else given

    def layout(m_total: float) -> ContactDesign:
        return design_layout(
            spec, part, candidates, material, m_total, search_progress=search_progress
        )

    def guideline_one(sp: DesignSpec, cd: ContactDesign, m_add: float):
        # the springs are sized once, with the offsets the run adopts
        placement = placement_stage(sp, part, cd)
        adopted = adopt_release_offsets(sp, placement, warnings)
        if adopted is not sp:  # analysed again with them (served from the search's memo)
            placement = None
        g = guideline_one_stage(adopted, part, cd, added_mass_kg=m_add, placement=placement)
        return adopted, g

    contacts = stage("layout", lambda: layout(part_mass + added))
    beside = _beside(spec, geometry, contacts, part_mass + added)
    try:
        spec, g1 = stage("guideline one", lambda: guideline_one(spec, contacts, added))
        smallest = g1.suspension.smallest_added_mass_kg
        if given is None and not g1.suspension.feasible and smallest is not None:
            beside.cancel()  # for the contacts without the carrier
            added = float(smallest)
            warnings.append(
                f"No suspension exists for the part alone ({part_mass * 1e3:.4g} g): the "
                f"design adds the smallest carrier that makes one, {added * 1e3:.4g} g, and "
                "recomputes the layout's forces with it."
            )
            contacts = stage("layout (with carrier)", lambda: layout(part_mass + added))
            beside = _beside(spec, geometry, contacts, part_mass + added)
            spec, g1 = stage(
                "guideline one (with carrier)", lambda: guideline_one(spec, contacts, added)
            )
    except BaseException:
        beside.cancel()
        raise
    return spec, contacts, g1, added, beside


def _wear(
    spec: DesignSpec,
    part: Part,
    contacts: ContactDesign,
    g1: GuidelineOneResult,
    total_mass_kg: float,
) -> WearStudy:
    """Stage 6 for the design: lever arm from the bottom star, exposed areas of its parts."""
    assert contacts.indenter is not None
    lever = float(np.mean(np.linalg.norm(contacts.supports.points_m[:, :2], axis=1)))
    return study_wear_from_spec(
        spec,
        total_mass_kg,
        part_material=spec.part.material,
        indenter_material=spec.indenter.material,
        exposed_areas_m2=exposed_areas(part, spec, contacts.indenter.radius_m, g1.suspension),
        lever_arm_m=lever,
    )


def _design_checks(
    spec: DesignSpec,
    geometry: tuple[Part, Candidates],
    contacts: ContactDesign,
    g1: GuidelineOneResult,
    stab: StabilityResult,
    wear: WearStudy,
) -> tuple[_checks.Check, ...]:
    """Every stage's checks, in the order of the stages."""
    part, candidates = geometry
    margin, torque_mm = spec.layout.margin, spec.layout.torque_length_mm
    return (
        *_checks.candidate_checks(candidates),
        *_checks.layout_checks(
            part, candidates, contacts, margin=margin, torque_length_mm=torque_mm
        ),
        *_checks.indenter_checks(contacts.indenter),
        *_checks.guideline_one_checks(g1),
        *_checks.stability_checks(stab, margin=margin),
        *_checks.wear_checks(wear),
    )


def _in_spec_words(study: AccuracyStudy) -> AccuracyStudy:
    """The accuracy stage's notes with the spec keys a design's reader sets, not the flags of
    ``kcdesign accuracy`` (:func:`~kcdesign.pipeline.hints.spec_key_hints`)."""
    notes = tuple(spec_key_hints(n) for n in study.analysis.notes)
    return dataclasses.replace(study, analysis=dataclasses.replace(study.analysis, notes=notes))


def run_design(
    spec: DesignSpec,
    *,
    progress: StageProgress | None = None,
    search_progress: SearchProgress | None = None,
    geometry: tuple[Part, Candidates] | None = None,
) -> DesignResult:
    """Run every stage of the method on ``spec``; ``progress(stage, seconds)`` after each.

    ``search_progress(fraction, seconds_left, best_q_m)`` is passed to the layout search, which
    calls it after each chunk of a long search. ``geometry`` is the part and candidates of
    stages 1–2 when already computed for this spec's ``[part]`` and ``[candidates]`` (a study
    shares them between the variants of one geometry).

    Raises
    ------
    InputError
        A spec value or the part's file is unusable (names the key or file).
    InfeasibleDesign
        No layout satisfies the checks (names the stage and what to change).
    """
    options = DesignOptions.from_spec(spec)  # every spec key checked before the first stage
    timings: dict[str, float] = {}

    def stage(name: str, fn: Callable[[], Any]) -> Any:
        t0 = time.perf_counter()
        out = fn()
        timings[name] = time.perf_counter() - t0
        if progress is not None:
            progress(name, timings[name])
        return out

    def record(name: str, seconds: float, *, before: str | None = None) -> None:
        """A stage timed elsewhere (in the second process), listed before stage ``before``."""
        items = list(timings.items())
        at = next((i for i, (k, _) in enumerate(items) if k == before), len(items))
        items.insert(at, (name, seconds))
        timings.clear()
        timings.update(items)
        if progress is not None:
            progress(name, seconds)

    t_start = time.perf_counter()

    material = options.part_material
    part, candidates, warnings = _geometry(spec, stage, geometry)
    spec, contacts, g1, added, beside = _layout_and_guideline_one(
        spec, (part, candidates), material, stage, warnings, search_progress
    )
    try:
        carrier_studies = _carrier_studies(spec, part, contacts, g1, added)
        total = float(part.mass_kg) + added
        wear = stage("wear", lambda: _wear(spec, part, contacts, g1, total))
        seating = stage(
            "seating",
            lambda: seating_stage(
                options, contact_list(contacts), contacts.indenter.radius_m, g1.suspension, total
            ),
        )
        stab, stab_seconds, least, least_seconds = beside.result()
    except BaseException:
        beside.cancel()
        raise
    record("stability", stab_seconds, before="wear")  # the method's order
    result = DesignResult(
        spec=spec,
        part=part,
        material=material,
        candidates=candidates,
        contacts=contacts,
        guideline_one=g1,
        added_mass_kg=added,
        carrier_studies=carrier_studies,
        stability=stab,
        wear=wear,
        checks=_design_checks(spec, (part, candidates), contacts, g1, stab, wear),
        warnings=tuple(spec_key_hints(w) for w in warnings),  # a spec's words, not flags
        stage_seconds=timings,
    )
    wear = wear_with_microslip(wear, seating, indenter_radius_m=contacts.indenter.radius_m)
    checks = _checks.with_seating_checks(result.checks, seating, g1.suspension)
    result = dataclasses.replace(result, seating=seating, wear=wear, checks=checks)
    # Stage 8 reads the contacts as the result names them (C1…C7); timings is shared. Its
    # seconds include the least sensitive layout's, found beside guideline one.
    t0 = time.perf_counter()
    accuracy = _in_spec_words(
        accuracy_stage(
            spec, part, candidates, contacts, result.contact_list, g1, total, least_sensitive=least
        )
    )
    record("accuracy", time.perf_counter() - t0 + least_seconds)
    return dataclasses.replace(
        result,
        accuracy=accuracy,
        stage_seconds=timings,
        run_seconds=time.perf_counter() - t_start,
    )
