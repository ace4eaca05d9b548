"""The options of an inspection mission (:func:`~pierguard.inspection.survey.plan_inspection`) and their defaults."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.inspection.camera import Camera

MODES = ("video", "stills")
"""Inspection modes: pile-centred video passes (default) or stop-and-shoot stills."""
DEFAULT_STANDOFF = 1.0
"""m from a pile's surface to its column passes."""
DEFAULT_OVERLAP = 0.1
"""Share of a pass's footprint shared with its neighbour's."""
DEFAULT_COVERAGE = 0.995
"""Share of the reachable target surface the cover stops at."""
DEFAULT_SPEED = 0.5
"""m/s along passes and transfers (ArduSub's WPNAV_SPEED is set to it on export)."""


@dataclass(frozen=True)
class InspectionSpec:
    """What an inspection flies: the mode (one of :data:`MODES`), the share of the reachable surface the cover stops
    at, the column passes' standoff (m) and footprint overlap, and the speed (m/s) along passes and transfers."""

    mode: str = "video"
    coverage: float = DEFAULT_COVERAGE
    standoff: float = DEFAULT_STANDOFF
    overlap: float = DEFAULT_OVERLAP
    speed: float = DEFAULT_SPEED

    def check(self, camera: Camera, clearance: float) -> None:
        """Raise :class:`PierGuardError` unless the options suit ``camera`` and the map's ``clearance``."""
        if self.mode not in MODES:
            raise PierGuardError(f"--mode {self.mode!r}: choose one of {', '.join(MODES)}")
        if not (np.isfinite(self.coverage) and 0 < self.coverage <= 1):
            raise PierGuardError(f"--coverage must lie in (0, 1], got {self.coverage:g}")
        if not camera.min_range <= self.standoff <= camera.max_range:
            raise PierGuardError(f"--standoff {self.standoff:g} m lies outside the camera's range "
                                 f"{camera.min_range:g}..{camera.max_range:g} m")
        if not (np.isfinite(self.speed) and self.speed > 0):
            raise PierGuardError(f"--speed must be a positive number of m/s, got {self.speed:g}")
        if not 0 <= self.overlap < 1:
            raise PierGuardError(f"--overlap must lie in [0, 1), got {self.overlap:g}")
        if camera.max_range <= clearance:
            raise PierGuardError(f"the camera's range {camera.max_range:g} m does not reach past the {clearance:g} m "
                                 "clearance: nothing can be seen")
