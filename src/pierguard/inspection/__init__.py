"""Inspection missions: the structure, what to inspect, a camera model, video passes and stills, the tour, patterns.

``plan_inspection(safe, default_targets(grid, structure), camera=Camera(), launch=default_launch(safe),
join=grid_join, structure=structure)`` plans a video inspection of every pile and the deck
underside, with ``safe = SafeMap(grid, clearance)`` and ``structure = find_structure(grid)``;
the ``pierguard inspect`` command injects the PierGuard planner as the joiner.
"""

from pierguard.inspection.camera import Camera, CameraError
from pierguard.inspection.cover import greedy_cover, weighted_cover
from pierguard.inspection.report import coverage_report
from pierguard.inspection.structure import Pile, Structure, find_structure
from pierguard.inspection.survey import MODES, Inspection, default_launch, grid_join, plan_inspection, rescore
from pierguard.inspection.targets import Surface, TargetError, box_targets, default_targets, mask_targets, pile_targets

__all__ = ["MODES", "Camera", "CameraError", "Inspection", "Pile", "Structure", "Surface", "TargetError", "box_targets",
           "coverage_report", "default_launch", "default_targets", "find_structure", "greedy_cover", "grid_join",
           "mask_targets", "pile_targets", "plan_inspection", "rescore", "weighted_cover"]
