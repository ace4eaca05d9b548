"""Inspection missions: what to inspect, a camera model, viewpoints and coverage, the tour, and patterns.

``plan_inspection(grid, default_targets(grid), camera=Camera(), clearance=0.5,
launch=default_launch(grid, 0.5), join=grid_join)`` plans a coverage tour; the
``pierguard inspect`` command injects the PierGuard planner as the joiner.
"""

from pierguard.inspection.camera import Camera, CameraError
from pierguard.inspection.cover import greedy_cover
from pierguard.inspection.survey import Inspection, default_launch, grid_join, plan_inspection
from pierguard.inspection.targets import Surface, TargetError, box_targets, default_targets, mask_targets, pile_targets

__all__ = ["Camera", "CameraError", "Inspection", "Surface", "TargetError", "box_targets", "default_launch",
           "default_targets", "greedy_cover", "grid_join", "mask_targets", "pile_targets", "plan_inspection"]
