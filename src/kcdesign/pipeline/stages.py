"""The stage adapters: one function per stage of the method, from the pipeline's inputs to the
stage's own API (SI numbers, no spec below this module).

Each adapter takes the spec (or its :class:`~kcdesign.pipeline.options.DesignOptions`) and the
results before it, calls the stage's entry point and returns its typed result. Adding a stage is
one adapter here, one field on :class:`~kcdesign.pipeline.result.DesignResult` and one report
section (``docs/develop.md``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from kcdesign.accuracy.analysis import AccuracyOptions
from kcdesign.accuracy.layout import LeastSensitiveLayout
from kcdesign.accuracy.stage import (
    AccuracyStudy,
    DesignMounts,
    LayoutSearch,
    least_sensitive_for_design,
    study_accuracy,
)
from kcdesign.constants import STANDARD_GRAVITY
from kcdesign.contact.indenter import PinReach, pin_reach
from kcdesign.contact.traction_limit import TractionStressRule
from kcdesign.errors import InfeasibleDesign, InputError, require_finite
from kcdesign.geometry import (
    Candidates,
    Part,
    PartPose,
    box_part,
    find_candidates,
    read_part,
    unit_scale,
)
from kcdesign.geometry.contacts import ContactTable, contact_names
from kcdesign.geometry.contacts import contact_table as contact_table  # the one builder
from kcdesign.layout.coupled import ContactDesign, ContactProblem, IndenterChoice, solve_contacts
from kcdesign.layout.freedom import detect_free_rotation
from kcdesign.layout.search import LayoutOptions
from kcdesign.layout.search import Progress as SearchProgress  # the search's own type
from kcdesign.materials import Material, get_material
from kcdesign.pipeline.layout import LayoutStageResult as LayoutStageResult  # re-exported
from kcdesign.pipeline.layout import layout_stage as layout_stage  # the adapter of stage 3 alone
from kcdesign.pipeline.layout import side_faces as side_faces  # moved: `kcdesign layout` uses it
from kcdesign.pipeline.layout import size_error_scorer as size_error_scorer  # moved, as above
from kcdesign.pipeline.options import DesignOptions, check_spec, wear_model
from kcdesign.pipeline.result import BOTTOM_NORMAL, Contact, GuidelineOneResult
from kcdesign.placement import PlacementResult, analyse_placement
from kcdesign.seating import ContactPhysicsStudy, SuspensionTraction, study_contact_physics
from kcdesign.spec import CandidatesSpec, DesignSpec, PartSpec
from kcdesign.stability import (
    ForceLimits,
    Grasp,
    StabilityOptions,
    StabilityResult,
    check_grasp,
)
from kcdesign.suspension.slip import (
    SuspensionLoads,
    SuspensionResult,
    SuspensionRules,
    size_suspension,
)
from kcdesign.suspension.springs import SpringBounds
from kcdesign.units import si_fields, si_value
from kcdesign.wear.archard import softer_hardness_pa
from kcdesign.wear.microslip import microslip_per_placement, with_microslip
from kcdesign.wear.stage import WearSettings, WearStudy, study_wear


def part_from_spec(part_spec: PartSpec, spec: DesignSpec | None = None) -> Part:
    """Stage 1: the part of a design spec's ``[part]`` table, posed and with its mass.

    ``file`` paths are relative to the spec file. The mass is ``mass_kg``, else
    ``density_kg_m3`` × volume, else the material's density × volume.

    Raises
    ------
    InputError
        What :func:`~kcdesign.geometry.read_part` raises (with ``closed=True``: a mesh that
        repair cannot close is refused; ``[part] body`` picks one body of several); a part
        whose mass can be neither taken nor derived (a point cloud without ``mass_kg``).
    """
    material = get_material(part_spec.material, what="[part] material")
    density, label = part_spec.density_kg_m3, "density"
    if part_spec.mass_kg is None and density is None:
        density, label = material.density_kg_m3, f"{material.key} density"
        if density is None:
            raise InputError(
                f"[part]: no mass_kg, no density_kg_m3 and material {material.key} has no "
                "density; give mass_kg"
            )
    if part_spec.box_mm:
        # the box's lengths are in [part] units (mm unless it says otherwise)
        L, W, T = (v * unit_scale(part_spec.units or "mm") for v in part_spec.box_mm)
        box = box_part(
            L, W, T, mass_kg=part_spec.mass_kg, density_kg_m3=density, density_label=label
        )
        return dataclasses.replace(box, input_units=part_spec.units or "mm")
    path = spec.resolve_path(part_spec.file) if spec is not None else Path(part_spec.file)
    return read_part(
        path,
        units=part_spec.units,
        pose=PartPose(
            up=part_spec.up,
            rotation_deg=part_spec.rotation_deg or None,
            com_mm=part_spec.com_mm or None,
        ),
        mass_kg=part_spec.mass_kg,
        density_kg_m3=density,
        density_label=label,
        body=part_spec.body,
        closed=True,  # the mass and the indenter-room check need a closed surface
    )


def candidates_from_spec(part: Part, candidates_spec: CandidatesSpec) -> Candidates:
    """Stage 2: :func:`~kcdesign.geometry.find_candidates` with a spec's ``[candidates]`` table.

    Its quoted fields (``spacing_mm``, ...) go through the unit table (:func:`si_fields`).
    """
    return find_candidates(part, **si_fields(dataclasses.asdict(candidates_spec)))


#: The keys of :attr:`DesignOptions.layout` that describe the indenters (the rest are the
#: side search's :class:`~kcdesign.layout.search.LayoutOptions`).
INDENTER_KEYS = ("pin_diameter_m", "pin_length_m", "sizes_m", "radius_m", "pressure_ratio")


def contact_groups(
    layout: Mapping[str, Any],
    indenter_material: Material,
    part_material: Material,
    *,
    pin_reach_m: float | None = None,
) -> tuple[IndenterChoice, LayoutOptions]:
    """The :class:`~kcdesign.layout.coupled.IndenterChoice` and the search's
    :class:`~kcdesign.layout.search.LayoutOptions` of :attr:`DesignOptions.layout` (SI), with
    the pins' reach to the frame, m (:func:`pin_reach_from_spec`)."""
    indenter = {k: v for k, v in layout.items() if k in INDENTER_KEYS}
    search = {k: v for k, v in layout.items() if k not in INDENTER_KEYS}
    return (
        IndenterChoice(indenter_material, part_material, pin_reach_m=pin_reach_m, **indenter),
        LayoutOptions(**search),
    )


def pin_reach_from_spec(spec: DesignSpec, part: Part, candidates: Candidates) -> PinReach:
    """How far the side pins reach to the fixture's frame (sets the default pin length).

    From the side candidates' outline and ``[indenter] frame_clearance_mm`` (default a quarter
    of the part's largest in-plane size); :func:`kcdesign.contact.indenter.pin_reach`.
    """
    clearance = spec.indenter.frame_clearance_mm
    return pin_reach(
        candidates.side_points_m,
        candidates.side_normals,
        part_size_m=float(max(part.size_m[:2])),
        frame_clearance_m=si_value("frame_clearance_mm", clearance)[1],
    )


def design_layout(
    spec: DesignSpec,
    part: Part,
    candidates: Candidates,
    material: Material,
    total_mass_kg: float,
    *,
    search_progress: SearchProgress | None = None,
) -> ContactDesign:
    """Stage 3: supports, side layout with indenter room, reactions, indenter (iterated).

    Raises
    ------
    InfeasibleDesign
        No four side contacts are force closed with ε above the margin and room for the
        indenters, or no three supports surround the centre of mass.
    """
    options = DesignOptions.from_spec(spec)
    reach = pin_reach_from_spec(spec, part, candidates).reach_m
    indenters, layout_options = contact_groups(
        options.layout, options.indenter_material, material, pin_reach_m=reach
    )
    if (
        spec.layout.allow_free_rotation
        and detect_free_rotation(candidates.side_points_m, candidates.side_normals).free
    ):
        # the rotation may stay free: the contacts restrain the translations as well as they can
        return _translation_contacts(candidates, part, total_mass_kg, indenters, layout_options)
    contacts = solve_contacts(
        ContactProblem(
            candidates.side_points_m,
            candidates.side_normals,
            candidates.bottom_points_m,
            total_mass_kg=total_mass_kg,
            mesh=part.mesh,
            faces=side_faces(part, candidates) if spec.layout.refine else None,
            refine_step_m=candidates.spacing_m,
        ),
        indenters,
        layout_options,
        progress=search_progress,
        accuracy_scorer=size_error_scorer,
    )
    best = contacts.side.best
    freedom = detect_free_rotation(
        candidates.side_points_m,
        candidates.side_normals,
        min_restoring_moment_m=None if best is None else best.min_restoring_moment_m,
    )
    if freedom.free and not spec.layout.allow_free_rotation:
        raise InfeasibleDesign(f"layout stage: {freedom.message}")
    if not contacts.feasible or contacts.side.best is None or contacts.indenter is None:
        raise InfeasibleDesign(
            f"layout stage: {contacts.message or contacts.side.message} "
            f"({candidates.n_side} side and {candidates.n_bottom} bottom candidates tried); "
            "lower [layout] margin, use slender indenters ([indenter] pin_diameter_mm), "
            "add candidates ([candidates] spacing_mm) or check the part's geometry"
        )
    return contacts


def _translation_contacts(
    candidates: Candidates,
    part: Part,
    total_mass_kg: float,
    indenters: IndenterChoice,
    layout_options: LayoutOptions,
) -> ContactDesign:
    """Stage 3 for a part free in rotation (``[layout] allow_free_rotation``): the layout for
    the translations alone (:func:`kcdesign.layout.translation.solve_translation_contacts`)."""
    from kcdesign.layout.translation import solve_translation_contacts

    problem = ContactProblem(
        candidates.side_points_m,
        candidates.side_normals,
        candidates.bottom_points_m,
        total_mass_kg=total_mass_kg,
        mesh=part.mesh,
    )
    contacts = solve_translation_contacts(problem, indenters, layout_options)
    if not contacts.feasible or contacts.side.best is None or contacts.indenter is None:
        raise InfeasibleDesign(
            f"layout stage: {contacts.message} ({candidates.n_side} side and "
            f"{candidates.n_bottom} bottom candidates tried; the rotation about z is left free "
            "as [layout] allow_free_rotation allows)"
        )
    return contacts


def part_support_loads(contacts: ContactDesign, part_mass_kg: float) -> tuple[float, ...]:
    """The part's own share of the support loads, N (the suspension scales them with a carrier).

    The supports were laid out for whatever mass the layout stage carried; their loads split
    that weight, so the part's share is the same split of the part's weight.
    """
    loads = np.asarray(contacts.supports.loads_n, dtype=float)
    return tuple(loads * part_mass_kg * STANDARD_GRAVITY / loads.sum())


@dataclass(frozen=True, eq=False)
class SuspendedLayout:
    """The layout guideline one places and suspends (:func:`design_guideline_one`), SI.

    Attributes
    ----------
    side_points_m, side_normals : (4, 3) float
        The layout's side contacts (m, part frame at the CoM) and outward normals.
    nesting_index : int
        The nesting contact (index into the four).
    bottom_points_m : (3, 3) float, optional
        Bottom supports, m.
    side_normal_forces_n : sequence of float, optional
        Normal loads of the side contacts (S14 reactions, including F_n), N.
    support_loads_n : sequence of 3 float, optional
        Bottom support loads from statics, N.
    indenter_radius_m : float, optional
        The indenters' radius, m: with it (and both loads), each spring's force is also held
        within the stresses with friction of the contacts it drags
        (:func:`traction_rules`); without it, the slip bound alone.
    """

    side_points_m: Any
    side_normals: Any
    nesting_index: int
    bottom_points_m: Any = None
    side_normal_forces_n: Any = None
    support_loads_n: Any = None
    indenter_radius_m: float | None = None


def traction_rules(
    layout: SuspendedLayout, options: DesignOptions, friction: float
) -> tuple[TractionStressRule | None, TractionStressRule | None]:
    """The stress bounds of the bottom units and of the side spring (bottom, side), or Nones.

    The side spring drags the four side contacts (C1…C4, the nesting one among them) at their
    reactions, each platform unit one support (C5…C7) at the part's share of its load (the
    suspension scales it with a carrier); the materials are the spec's part and indenter.
    """
    if (
        layout.indenter_radius_m is None
        or layout.side_normal_forces_n is None
        or layout.support_loads_n is None
    ):
        return None, None
    side = tuple(float(f) for f in layout.side_normal_forces_n)
    bottom = tuple(float(f) for f in layout.support_loads_n)
    names = contact_names(len(side) + len(bottom))
    radius = float(layout.indenter_radius_m)

    def rule(names_: tuple[str, ...], forces: tuple[float, ...]) -> TractionStressRule:
        return TractionStressRule(
            names=names_,
            normal_forces_n=forces,
            radius_m=radius,
            part=options.part_material,
            indenter=options.indenter_material,
            friction=friction,
        )

    return rule(names[len(side) :], bottom), rule(names[: len(side)], side)


def design_guideline_one(
    spec: DesignSpec,
    layout: SuspendedLayout,
    *,
    mass_kg: float,
    part_size_m: float,
    friction: float | None = None,
    placement: PlacementResult | None = None,
) -> GuidelineOneResult:
    """Run placement and suspension for a layout, with the spec's settings.

    Parameters
    ----------
    spec : DesignSpec
        Uses ``[placement]``, ``[suspension]``, ``[loads] nesting_force_n`` and, for μ_s,
        ``[environment]`` (its ``friction`` or the library's value for the ``[indenter]``
        material on the ``[part]`` material in that environment).
    layout : SuspendedLayout
        The side contacts, the nesting one, the supports and their loads.
    mass_kg : float
        Mass of the part alone, kg.
    part_size_m : float
        Largest in-plane size of the part, m (scales the spring bounds).
    friction : float, optional
        Overrides μ_s.
    placement : PlacementResult, optional
        A placement analysis of the same layout and ``[placement]`` table to reuse (the
        pipeline evaluates several carrier masses on one placement Monte-Carlo).

    Returns
    -------
    GuidelineOneResult

    Raises
    ------
    InputError
        A spec value out of range (named by its key), bad contact arrays, impossible bounds.
    """
    check_spec(spec)
    options = DesignOptions.from_spec(spec)
    placement = placement or _analyse_placement(layout, options)
    bounds = SpringBounds.for_part(part_size_m, **options.spring_bounds)
    rules = dict(options.suspension)
    mu = options.friction if friction is None else friction
    bottom_rule, side_rule = traction_rules(layout, options, mu)
    loads = SuspensionLoads(
        mass_kg,
        spec.loads.nesting_force_n,
        mu,
        added_mass_kg=rules.pop("added_mass_kg"),
        support_loads_n=layout.support_loads_n,
        side_normal_forces_n=layout.side_normal_forces_n,
        bottom_traction_rule=bottom_rule,
        side_traction_rule=side_rule,
    )
    suspension = size_suspension(
        loads,
        placement.required_bottom_stroke_m,
        side_stroke_m=placement.required_side_stroke_m,
        rules=SuspensionRules(bounds=bounds, **rules),
    )
    return GuidelineOneResult(placement=placement, suspension=suspension)


def _analyse_placement(layout: SuspendedLayout, options: DesignOptions) -> PlacementResult:
    """The placement Monte-Carlo of the spec's ``[placement]`` table for a layout."""
    return analyse_placement(
        layout.side_points_m,
        layout.side_normals,
        layout.nesting_index,
        bottom_points_m=layout.bottom_points_m,
        **options.placement,
    )


def _suspended_layout(part: Part, contacts: ContactDesign) -> SuspendedLayout:
    """The layout stage's contacts as guideline one reads them."""
    lay = contacts.side.best
    assert lay is not None
    return SuspendedLayout(
        lay.points_m,
        lay.normals,
        list(lay.indices).index(lay.nesting_index),
        bottom_points_m=contacts.supports.points_m,
        side_normal_forces_n=lay.forces_n,
        support_loads_n=part_support_loads(contacts, float(part.mass_kg)),
        indenter_radius_m=None if contacts.indenter is None else contacts.indenter.radius_m,
    )


def placement_stage(spec: DesignSpec, part: Part, contacts: ContactDesign) -> PlacementResult:
    """Stage 4's placement analysis alone, with the spec's release offsets (the first half of
    :func:`guideline_one_stage`, which :func:`adopt_release_offsets` reads)."""
    check_spec(spec)
    return _analyse_placement(_suspended_layout(part, contacts), DesignOptions.from_spec(spec))


def guideline_one_stage(
    spec: DesignSpec,
    part: Part,
    contacts: ContactDesign,
    *,
    added_mass_kg: float,
    placement: PlacementResult | None = None,
) -> GuidelineOneResult:
    """Stage 4 at one carrier mass: placement (reused when given) and suspension."""
    stage_spec = dataclasses.replace(
        spec, suspension=dataclasses.replace(spec.suspension, added_mass_kg=added_mass_kg)
    )
    return design_guideline_one(
        stage_spec,
        _suspended_layout(part, contacts),
        mass_kg=float(part.mass_kg),
        part_size_m=float(max(part.size_m[:2])),
        placement=placement,
    )


def adopt_release_offsets(
    spec: DesignSpec, placement: PlacementResult, warnings: list[str]
) -> DesignSpec:
    """The spec with the placement stage's smallest-stroke offsets when its own miss the
    target (and a warning appended that says so); else ``spec`` itself.

    The spec's offsets (default: the thesis's 80 um and 0.3 deg, found for the 18 mm die) need
    not suit another layout; the placement analysis finds, for the actual layout, the offsets
    that reach the target probability with the smallest stroke. The run then continues with
    those, says so, and writes them into the spec as used (spec.toml).
    """
    p = placement
    if p.meets_target or p.best_offset_m is None or p.best_offset_rad is None:
        return spec
    pl = spec.placement
    new = dataclasses.replace(
        spec,
        placement=dataclasses.replace(
            pl,
            # unrounded: a rounded offset can fall below the minimum the check needs
            offset_um=p.best_offset_m * 1e6,
            offset_deg=math.degrees(p.best_offset_rad),
        ),
    )
    warnings.append(
        f"The spec's release offsets ({pl.offset_um:g} um, {pl.offset_deg:g} deg) let the part "
        f"touch a rigid side contact in {(1 - p.success_probability):.1%} of placements; the "
        f"design uses the smallest-stroke offsets for this layout instead "
        f"({new.placement.offset_um:g} um, {new.placement.offset_deg:g} deg)."
    )
    return new


def stability_stage(
    spec: DesignSpec, contacts: ContactDesign, total_mass_kg: float
) -> StabilityResult:
    """Stage 5: wrench hulls with friction and the disturbance capacities of the seven contacts."""
    lay = contacts.side.best
    assert lay is not None
    assert contacts.indenter is not None
    options = DesignOptions.from_spec(spec)
    supports = contacts.supports.points_m
    return check_grasp(
        Grasp(
            lay.points_m,
            lay.normals,
            supports,
            np.tile(BOTTOM_NORMAL, (len(supports), 1)),
            total_mass_kg=total_mass_kg,
        ),
        StabilityOptions(
            friction=options.friction,
            environment=spec.environment.name,
            cone_edges=spec.stability.cone_edges,
            torque_length_m=options.layout["torque_length_m"],
        ),
        ForceLimits(
            indenter_radius_m=contacts.indenter.radius_m,
            indenter_material=spec.indenter.material,
            part_material=spec.part.material,
            pressure_ratio=spec.indenter.pressure_ratio,
        ),
    )


def exposed_areas(
    result_part: Part, spec: DesignSpec, indenter_radius_m: float, suspension: SuspensionResult
) -> dict[str, float]:
    """Surface areas exposed to the vacuum per material, m² (an upper bound for outgassing).

    The part's whole surface (a mesh; a point cloud has no area and is left out), seven full
    indenter spheres, and both faces of every leaf of the springs (four side leaves; three
    folded units of four leaves each).
    """
    areas: dict[str, float] = {}

    def add(material: str, area: float) -> None:
        key = get_material(material).key
        areas[key] = areas.get(key, 0.0) + area

    if result_part.mesh is not None:
        add(spec.part.material, float(result_part.mesh.area))
    add(spec.indenter.material, 7 * 4 * math.pi * indenter_radius_m**2)
    for sizing, leaves in ((suspension.side, 4), (suspension.bottom, 12)):
        if sizing.design is not None:
            d = sizing.design
            add(spec.suspension.material, leaves * 2 * d.length_m * d.width_m)
    return areas


def study_wear_from_spec(
    spec: DesignSpec,
    mass_kg: float,
    *,
    part_material: str | Material | None = None,
    indenter_material: str | Material | None = None,
    exposed_areas_m2: Mapping[str | Material, float] | None = None,
    masses_kg: Sequence[float] | np.ndarray | None = None,
    lever_arm_m: float | None = None,
) -> WearStudy:
    """Stage 6: the wear Monte-Carlo, its mass sweep and the outgassing load (SPEC S1, S3, S9).

    Parameters
    ----------
    spec : DesignSpec
        ``[placement]`` (σ, offsets), ``[loads]`` (nesting force) and ``[wear]`` (iterations,
        seed, variant, lever arm, spring length, wear coefficient, outgassing times).
    mass_kg : float
        Mass the contacts carry, kg: the part plus any fixture mass the suspension added.
    part_material, indenter_material : str or Material, optional
        For the Archard volume's hardness (the softer of the two), used only when
        ``[wear] wear_coefficient`` is set.
    exposed_areas_m2 : mapping of material -> m², optional
        Exposed area per material (part, indenters, springs) for the outgassing load.
    masses_kg : sequence of float, optional
        Masses of the sweep (default: the thesis's 0.01–0.4 kg, plus ``mass_kg``).
    lever_arm_m : float, optional
        Distance from the centre of mass to a bottom support, m, e.g. the radius of the bottom
        star from the layout stage; replaces ``[wear] lever_arm_mm`` when given.

    Raises
    ------
    InputError
        A bad spec value (named by its key), a non-positive mass, or a wear coefficient
        without materials of known hardness.
    """
    from kcdesign.wear.model import check_mass

    mass_kg = check_mass(mass_kg)
    model = wear_model(spec)
    if lever_arm_m is not None:
        lever = require_finite(lever_arm_m, "lever_arm_m", positive=True)
        model = dataclasses.replace(model, lever_arm_m=lever)
    w = spec.wear
    k = hardness = None
    if w.wear_coefficient is not None:
        k = require_finite(w.wear_coefficient, "[wear] wear_coefficient", nonnegative=True)
        materials = [m for m in (part_material, indenter_material) if m is not None]
        hardness = softer_hardness_pa(*materials)
    settings = WearSettings(
        iterations=w.iterations,
        seed=w.seed,
        wear_coefficient=k,
        hardness_pa=hardness,
        outgassing_times_h=tuple(w.outgassing_times_h),
    )
    return study_wear(
        model, mass_kg, settings=settings, exposed_areas_m2=exposed_areas_m2, masses_kg=masses_kg
    )


def accuracy_stage(
    spec: DesignSpec,
    part: Part,
    candidates: Candidates,
    contacts: ContactDesign,
    contact_list: Sequence[Contact],
    g1: GuidelineOneResult,
    total_mass_kg: float,
    *,
    least_sensitive: LeastSensitiveLayout | None = None,
) -> AccuracyStudy:
    """Stage 7: exact constraint, tolerances, temperature, stiffness, modes, repeatability and
    the least sensitive layout (SPEC S16–S19; :func:`kcdesign.accuracy.stage.study_accuracy`).

    The carrier is the suspension's material; the part with its carrier has the part's mass
    distribution scaled to the total mass (the carrier's own inertia is not known).
    ``least_sensitive`` is :func:`least_sensitive_stage`'s result for the same inputs, when a
    run found it already (beside guideline one); None: found here.
    """
    table, options, search = _accuracy_inputs(
        spec, part, candidates, contacts, contact_list, total_mass_kg
    )
    s = g1.suspension
    return study_accuracy(
        table,
        options,
        mounts=DesignMounts(s.side_spring, s.bottom_spring, g1.placement),
        search=search,
        least_sensitive=least_sensitive,
    )


def least_sensitive_stage(
    spec: DesignSpec,
    part: Part,
    candidates: Candidates,
    contacts: ContactDesign,
    contact_list: Sequence[Contact],
    total_mass_kg: float,
) -> LeastSensitiveLayout:
    """The accuracy stage's least sensitive side layout (S19), which needs no springs
    (:func:`kcdesign.accuracy.stage.least_sensitive_for_design`): the same value
    :func:`accuracy_stage` finds itself when not given it."""
    return least_sensitive_for_design(
        *_accuracy_inputs(spec, part, candidates, contacts, contact_list, total_mass_kg)
    )


def _accuracy_inputs(
    spec: DesignSpec,
    part: Part,
    candidates: Candidates,
    contacts: ContactDesign,
    contact_list: Sequence[Contact],
    total_mass_kg: float,
) -> tuple[ContactTable, AccuracyOptions, LayoutSearch]:
    """The accuracy stage's contact table, options (no mounts yet) and layout search."""
    assert contacts.indenter is not None
    options = DesignOptions.from_spec(spec)
    inertia = part.inertia_kg_m2
    if inertia is not None and part.mass_kg:
        inertia = np.asarray(inertia, dtype=float) * (total_mass_kg / float(part.mass_kg))
    table = contact_table(contact_list, contacts.indenter.radius_m)
    accuracy_options = AccuracyOptions(
        part_material=spec.part.material,
        carrier_material=spec.suspension.material,
        indenter_material=spec.indenter.material,
        mass_kg=total_mass_kg,
        inertia_kg_m2=inertia,
    )
    search = LayoutSearch(
        candidate_points_m=candidates.side_points_m,
        candidate_normals=candidates.side_normals,
        margin=spec.layout.margin,
        torque_length_m=options.layout["torque_length_m"],
        body=contacts.body,
        mesh=part.mesh,
        chosen_indices=[
            c.index for role in ("nesting", "side") for c in contact_list if c.role == role
        ],
    )
    return table, accuracy_options, search


def seating_stage(
    options: DesignOptions,
    contacts: Sequence[Contact],
    indenter_radius_m: float,
    suspension: SuspensionResult,
    total_mass_kg: float,
) -> ContactPhysicsStudy:
    """Stage 7: seating (LCF of the rigid contacts and baselines), microslip, adhesion (§6).

    The suspended contacts drag their springs at the stroke: the bottom supports with
    ``k_unit · u``, the side (and nesting) contacts with the side spring's ``k · u``.
    """
    side = suspension.side.design
    side_q = None if side is None else side.stiffness_n_per_m * suspension.side_stroke_m
    margins = [m for m in (suspension.slip_margin, suspension.side_slip_margin) if m is not None]
    return study_contact_physics(
        contact_table(contacts, indenter_radius_m),
        part=options.part_material,
        indenter=options.indenter_material,
        friction=options.friction,
        mass_kg=total_mass_kg,
        traction=SuspensionTraction(
            bottom_tangential_force_n=suspension.bottom_tangential_force_n,
            side_tangential_force_n=side_q,
            slip_margin=min(margins) if margins else None,
        ),
    )


def wear_with_microslip(
    wear: WearStudy, physics: ContactPhysicsStudy, *, indenter_radius_m: float
) -> WearStudy:
    """The wear study with its microslip column (SPEC S21 beside S9) from the seating stage."""
    from kcdesign.contact import effective_modulus, effective_shear_modulus

    ind, part = physics.indenter, physics.part
    e_star = effective_modulus(
        ind.youngs_modulus_pa, ind.poisson_ratio, part.youngs_modulus_pa, part.poisson_ratio
    )
    g_star = effective_shear_modulus(
        ind.youngs_modulus_pa, ind.poisson_ratio, part.youngs_modulus_pa, part.poisson_ratio
    )
    bottom = [c.tangential_n for c in physics.contacts if c.role == "bottom"]
    side = [c.tangential_n for c in physics.contacts if c.role != "bottom"]
    per = microslip_per_placement(
        mass_kg=wear.design_mass_kg,
        nesting_force_n=wear.comparison.model.nesting_force_n,
        friction=physics.friction,
        bottom_tangential_force_n=max(bottom, default=0.0),
        side_tangential_force_n=max(side, default=0.0),
        radius_m=indenter_radius_m,
        e_star_pa=e_star,
        g_star_pa=g_star,
    )
    return dataclasses.replace(wear, comparison=with_microslip(wear.comparison, per))
