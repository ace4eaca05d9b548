"""The camera's flown poses: the stills the mission runner takes and frames along the video passes."""

from __future__ import annotations

import numpy as np

from pierguard.sim.frames import heading_to_map_yaw
from pierguard.sim.runner import MissionRunner

VIDEO_SPACING = 0.25
"""m flown between the camera poses recorded while the video runs."""


class Camera:
    """The camera's flown poses: a still when the runner logs one, and every :data:`VIDEO_SPACING` metres while video
    records."""

    def __init__(self) -> None:
        self.seen_log = 0
        self.recording = False
        self.last = None
        self.started = 0.0
        self.video_s = 0.0
        self.rows: list[tuple[float, np.ndarray, float, float, str]] = []
        self.actions: list[tuple[float, str, int, tuple]] = []

    def record(self, runner: MissionRunner, t: float, position: np.ndarray, heading: float) -> None:
        """Take what the runner's camera does at time ``t`` with the vehicle at ``position`` (map metres)."""
        yaw = float(heading_to_map_yaw(heading))
        for _, kind, target in runner.log[self.seen_log:]:
            self.actions.append((t, kind, target, tuple(float(v) for v in position)))
            if kind == "still":
                self.rows.append((t, position.copy(), yaw, runner.current_tilt, "still"))
            elif kind == "video-start" and not self.recording:
                self.recording, self.last, self.started = True, None, t
            elif kind == "video-stop" and self.recording:
                self.rows.append((t, position.copy(), yaw, runner.current_tilt, "video"))  # the pass's last frame
                self.recording = False
                self.video_s += t - self.started
        self.seen_log = len(runner.log)
        if self.recording and (self.last is None or np.linalg.norm(position - self.last) >= VIDEO_SPACING):
            self.rows.append((t, position.copy(), yaw, runner.current_tilt, "video"))
            self.last = position.copy()

    def poses(self) -> dict:
        rows = self.rows
        return {"time": np.array([r[0] for r in rows]), "position": np.array([r[1] for r in rows]).reshape(-1, 3),
                "yaw": np.array([r[2] for r in rows]), "tilt": np.array([r[3] for r in rows]),
                "kind": np.array([r[4] for r in rows]), "video_s": self.video_s}
