"""The design's one typed result: :class:`DesignResult` (``to_dict`` is result.json).

A stage added to the pipeline adds one field here and one entry in :meth:`DesignResult.to_dict`
(see ``docs/develop.md``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from kcdesign import __version__
from kcdesign.accuracy.stage import AccuracyStudy
from kcdesign.contact import IndenterSizing
from kcdesign.geometry import Candidates, Part
from kcdesign.geometry.contacts import contact_names
from kcdesign.layout.coupled import ContactDesign
from kcdesign.layout.search import Layout
from kcdesign.materials import Material
from kcdesign.pipeline.checks import Check
from kcdesign.placement import PlacementResult
from kcdesign.seating import ContactPhysicsStudy
from kcdesign.spec import DesignSpec, spec_to_dict
from kcdesign.stability import StabilityResult
from kcdesign.suspension.slip import SuspensionResult
from kcdesign.wear.stage import WearStudy

#: Version of the result.json layout; bump on any incompatible change.
RESULT_SCHEMA_VERSION = 1

#: Outward normal of a bottom support's contact on the part (the part's bottom face).
BOTTOM_NORMAL = np.array([0.0, 0.0, -1.0])


@dataclass(frozen=True)
class GuidelineOneResult:
    """Guideline one of one design: its placement and its suspension (``to_dict``: result.json's
    two entries; the adapter is :func:`kcdesign.pipeline.stages.design_guideline_one`)."""

    placement: PlacementResult
    suspension: SuspensionResult

    def to_dict(self) -> dict[str, Any]:
        """``{"placement": ..., "suspension": ...}``."""
        return {"placement": self.placement.to_dict(), "suspension": self.suspension.to_dict()}


@dataclass(frozen=True)
class Contact:
    """One contact of the design in the part frame.

    Attributes
    ----------
    name : str
        ``C1`` … ``C7`` (:func:`kcdesign.geometry.contacts.contact_names`).
    role : str
        ``nesting`` (the side contact that pushes with F_n), ``side`` (the three rigid side
        contacts) or ``bottom`` (the three supports).
    index : int
        The candidate it sits on.
    position_m : (3,) float, m
    normal : (3,) float
        Outward normal of the part's surface.
    force_n : float, N
    """

    name: str
    role: str
    index: int
    position_m: np.ndarray
    normal: np.ndarray
    force_n: float

    def to_dict(self) -> dict[str, Any]:
        """result.json's row (position in mm)."""
        return {
            "role": self.role,
            "index": self.index,
            "position_mm": (np.asarray(self.position_m) * 1e3).tolist(),
            "normal": np.asarray(self.normal).tolist(),
            "force_n": self.force_n,
        }


@dataclass(frozen=True)
class CarrierStudy:
    """The suspension's verdict at one added (carrier) mass, on the design's placement."""

    added_mass_kg: float
    suspension: SuspensionResult

    def to_dict(self) -> dict[str, Any]:
        s = self.suspension
        return {
            "added_mass_kg": self.added_mass_kg,
            "total_mass_kg": s.total_mass_kg,
            "tangential_force_limit_n": s.tangential_force_limit_n,
            "feasible": s.feasible,
            "reasons": list(s.reasons),
        }


@dataclass(frozen=True)
class DesignResult:
    """Everything a design run found; ``to_dict`` is result.json.

    Attributes
    ----------
    spec : DesignSpec
        The spec as used (with any release offsets the run adopted).
    part : Part
        The posed part (part frame: origin at the centre of mass, z up, metres).
    material : Material
        The part's material.
    candidates : Candidates
    contacts : ContactDesign
        Supports, side layout with indenter room, reactions and the indenter.
    guideline_one : GuidelineOneResult
        Placement and suspension at the design's added mass.
    added_mass_kg : float
        Carrier mass the design uses (given, or the smallest that makes a suspension exist).
    carrier_studies : tuple of CarrierStudy
        The suspension verdict without a carrier and with the reference's carrier.
    stability : StabilityResult
    wear : WearStudy
    checks : tuple of Check
    seating : ContactPhysicsStudy or None
        Seating (LCF), microslip, stresses with friction and adhesion of the contacts (§6).
    warnings : tuple of str
    stage_seconds : dict of str -> float
        Wall seconds of each stage, in the method's order (a stage run beside guideline one,
        :mod:`kcdesign.pipeline.concurrent`, timed in its own process).
    accuracy : AccuracyStudy or None
        Exact constraint, tolerances, temperature, stiffness, modes, repeatability and the least
        sensitive layout (SPEC S16–S19); None only for results built without that stage.
    run_seconds : float
        Wall seconds of :func:`~kcdesign.pipeline.run.run_design` from its first stage to its
        last: less than the stages' sum where stages ran side by side (0 for a result built
        otherwise; the report's footer then gives the sum).
    """

    spec: DesignSpec
    part: Part
    material: Material
    candidates: Candidates
    contacts: ContactDesign
    guideline_one: GuidelineOneResult
    added_mass_kg: float
    carrier_studies: tuple[CarrierStudy, ...]
    stability: StabilityResult
    wear: WearStudy
    checks: tuple[Check, ...]
    seating: ContactPhysicsStudy | None = None
    warnings: tuple[str, ...] = ()
    stage_seconds: dict[str, float] = field(default_factory=dict)
    accuracy: AccuracyStudy | None = None
    run_seconds: float = 0.0

    @property
    def indenter(self) -> IndenterSizing:
        """The indenter sized for the largest contact force of the final layout."""
        assert self.contacts.indenter is not None  # a feasible ContactDesign has one
        return self.contacts.indenter

    @property
    def layout(self) -> Layout:
        """The chosen side layout (with room for the indenters)."""
        best = self.contacts.side.best
        assert best is not None  # run_design raises InfeasibleDesign otherwise
        return best

    @property
    def total_mass_kg(self) -> float:
        """Part plus carrier, kg."""
        return float(self.part.mass_kg) + self.added_mass_kg

    @property
    def passed(self) -> bool:
        """True when every check passed."""
        return all(c.passed for c in self.checks)

    @property
    def contact_list(self) -> tuple[Contact, ...]:
        """The seven contacts C1…C7: the four side contacts, then the three supports."""
        return contact_list(self.contacts)

    def contact_rows(self) -> list[dict[str, Any]]:
        """:attr:`contact_list` as dicts: name, role, index, position_m, normal, force_n."""
        return [
            {
                "name": c.name,
                "role": c.role,
                "index": c.index,
                "position_m": c.position_m,
                "normal": c.normal,
                "force_n": c.force_n,
            }
            for c in self.contact_list
        ]

    def to_dict(self) -> dict[str, Any]:
        contacts = [c.to_dict() for c in self.contact_list]
        layout = self.contacts.to_dict()
        layout.update(
            {
                "side_contacts": [c for c in contacts if c["role"] != "bottom"],
                "bottom_supports": [c for c in contacts if c["role"] == "bottom"],
                "min_restoring_moment": self.layout.min_restoring_moment_m * 1e3,
                "min_restoring_moment_unit": "N*mm per N",
                "epsilon": self.layout.epsilon,
                "torque_length_mm": self.spec.layout.torque_length_mm,
                "nesting_force_n": self.spec.loads.nesting_force_n,
                "tipping_margin_mm": self.contacts.supports.tipping_margin_m * 1e3,
            }
        )
        stability = self.stability.to_dict()
        for bulky in ("hull", "planar_hull"):
            stability.pop(bulky, None)
        g1 = self.guideline_one.to_dict()
        g1["suspension"]["carrier_studies"] = [c.to_dict() for c in self.carrier_studies]
        g1["suspension"]["design_added_mass_kg"] = self.added_mass_kg
        return {
            "schema_version": RESULT_SCHEMA_VERSION,
            "tool": {"name": "kcdesign", "version": __version__},
            "title": self.spec.title,
            "part": {
                "name": self.spec.part.name,
                "material": self.material.key,
                **self.part.to_dict(),
            },
            "candidates": self.candidates.to_dict(),
            "layout": layout,
            "indenter": self.indenter.to_dict(),
            **g1,
            "stability": stability,
            "wear": self.wear.to_dict(),
            "accuracy": None if self.accuracy is None else self.accuracy.to_dict(),
            "seating": None if self.seating is None else self.seating.to_dict(),
            "checks": [c.to_dict() for c in self.checks],
            "passed": self.passed,
            "warnings": list(self.warnings),
            "stage_seconds": dict(self.stage_seconds),
            "spec": spec_to_dict(self.spec),
        }


def contact_list(contacts: ContactDesign) -> tuple[Contact, ...]:
    """The seven contacts C1…C7 of a layout stage's result: the four side contacts (nesting
    and side roles), then the three supports (:attr:`DesignResult.contact_list`)."""
    lay, sup = contacts.side.best, contacts.supports
    assert lay is not None  # run_design raises InfeasibleDesign otherwise
    roles = ["nesting" if i == lay.nesting_index else "side" for i in lay.indices]
    roles += ["bottom"] * len(sup.indices)
    points = [*lay.points_m, *sup.points_m]
    normals = [*lay.normals, *([BOTTOM_NORMAL] * len(sup.indices))]
    forces = [*lay.forces_n, *sup.loads_n]
    indices = [*lay.indices, *sup.indices]
    return tuple(
        Contact(name, role, int(i), p, n, float(f))
        for name, role, i, p, n, f in zip(
            contact_names(len(roles)), roles, indices, points, normals, forces, strict=True
        )
    )
