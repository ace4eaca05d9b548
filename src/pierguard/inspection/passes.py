"""Video passes: straight legs flown with the camera held on the structure, and what each one sees.

Two kinds, as piles are inspected in practice (continuous video, passes spaced for overlap):

- **column**: a vertical leg beside a pile, from the mudline to the deck (or the
  surface), at ``standoff`` metres from the pile's surface, the camera level and on
  the pile. Stations ring each pile at :func:`station_spacing` (half the camera's
  horizontal footprint at the standoff), each facing the nearest point of the pile's
  footprint; where a brace or the clearance cuts the column, each free run is its own
  pass.
- **deck**: a horizontal lane under the deck with the camera looking straight up,
  travelling along x; lanes every ``lane_spacing`` metres across at each of
  :data:`DECK_STANDOFFS` below the underside, cut where the clearance cuts them.

What a pass sees is the union of what the camera sees (:func:`~pierguard.inspection.camera.seen`)
from poses sampled along it every :data:`SAMPLE_STEP` metres: video frames are far
denser, so this is conservative. Every pass keeps the clearance (exact check) and lies
in the water reachable from the launch point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from pierguard.collision.safemap import SafeMap
from pierguard.inspection.camera import Camera, in_view, seen
from pierguard.inspection.structure import Structure
from pierguard.inspection.targets import DECK, Surface
from pierguard.progress import Progress

SAMPLE_STEP = 0.25
"""m: spacing of the camera poses scored along a pass."""
DECK_STANDOFFS = (0.75, 1.5, 2.25)
"""m: distances below the deck's underside at which deck lanes are offered (the nearest the clearance allows first)."""


@dataclass(frozen=True)
class Pass:
    """One straight leg flown recording video (or a held still where ``ends`` is one point).

    Attributes
    ----------
    kind : str
        ``"column"``, ``"deck"`` or ``"still"``.
    ends : ndarray (2, 3) or (1, 3)
        Map metres.
    yaw, tilt : float
        Camera heading (map yaw, radians from +x anticlockwise) and tilt (radians, up positive) held along it.
    target : int
        The pile number it looks at, or :data:`~pierguard.inspection.targets.DECK`.
    focus : ndarray (2,)
        Plan point the camera is held on (the pile's nearest point; for deck lanes the lane's far end).
    sees : ndarray of int
        Surface elements it sees.
    """

    kind: str
    ends: np.ndarray
    yaw: float
    tilt: float
    target: int
    focus: np.ndarray
    sees: np.ndarray

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.ends[-1] - self.ends[0]))

    def samples(self) -> np.ndarray:
        """Poses' positions (m, 3) scored along the pass, both ends included."""
        count = max(1, int(np.ceil(self.length / SAMPLE_STEP))) + 1 if len(self.ends) > 1 else 1
        t = np.linspace(0.0, 1.0, count)[:, None]
        return self.ends[0] * (1 - t) + self.ends[-1] * t


def station_spacing(camera: Camera, standoff: float, overlap: float) -> float:
    """m between neighbouring column stations: half the horizontal footprint at ``standoff``, less the overlap."""
    return max(0.25, (1.0 - overlap) * standoff * np.tan(np.radians(camera.horizontal_fov) / 2))


def lane_spacing(camera: Camera, depth: float, overlap: float) -> float:
    """m between deck lanes ``depth`` below the deck: the across-track footprint (the horizontal field of view) less
    the overlap, no wider than the incidence limit allows."""
    half = min(np.radians(camera.horizontal_fov) / 2, np.radians(camera.max_incidence))
    return max(0.25, (1.0 - overlap) * 2.0 * depth * np.tan(half))


class Scorer:
    """What a camera sees from poses: a k-d tree over the elements and the raw map's sight lines."""

    def __init__(self, safe: SafeMap, surface: Surface, camera: Camera) -> None:
        self.safe, self.surface, self.camera = safe, surface, camera
        self.tree = cKDTree(surface.centres)

    def sees(self, positions: np.ndarray, yaw: float, tilt: float) -> tuple[np.ndarray, np.ndarray]:
        """Elements seen from any of ``positions`` (m, 3) with one heading and tilt, and those framed (in view
        before occlusion); both sorted int arrays."""
        s = self.surface
        found, framed = [], []
        for position in positions:
            near = np.asarray(self.tree.query_ball_point(position, self.camera.max_range), dtype=np.int64)
            if not len(near):
                continue
            view = in_view(self.camera, position, yaw, tilt, s.centres[near], s.normals[near], s.faces[near])
            framed.append(near[view])
            found.append(near[seen(self.camera, self.safe.sight, position, yaw, tilt, s.centres[near],
                                   s.normals[near], s.faces[near], self.safe.grid.resolution, framed=view)])
        join = (lambda parts: np.unique(np.concatenate(parts)) if parts else np.empty(0, np.int64))
        return join(found), join(framed)


def column_passes(safe: SafeMap, structure: Structure, scorer: Scorer, reach: np.ndarray, standoff: float,
                  overlap: float) -> tuple[list[Pass], np.ndarray]:
    """Column passes around every pile (see the module notes), and the elements any of them framed."""
    grid = safe.grid
    res = grid.resolution
    spacing = station_spacing(scorer.camera, standoff, overlap)
    heights = grid.origin[2] + res * (np.arange(grid.shape[2]) + 0.5)
    passes, framed = [], []
    for pile in structure.piles:
        plan = (structure.pile_label == pile.number + 1).any(axis=2)
        cells = np.argwhere(plan)
        pad = int(np.ceil((standoff + safe.clearance) / res)) + 2
        lo = np.maximum(cells.min(axis=0) - pad, 0)
        hi = np.minimum(cells.max(axis=0) + pad + 1, np.array(plan.shape))
        local = plan[lo[0]:hi[0], lo[1]:hi[1]]
        distance, nearest = ndimage.distance_transform_edt(~local, return_indices=True)
        ring = np.argwhere(np.abs(distance * res - (standoff + 0.5 * res)) <= 0.5 * res)
        if not len(ring):
            continue
        plan_xy = grid.origin[:2] + res * (ring + lo + 0.5)
        angle = np.arctan2(plan_xy[:, 1] - pile.centre[1], plan_xy[:, 0] - pile.centre[0])
        order = np.argsort(angle, kind="stable")
        kept = [order[0]]
        for index in order[1:]:
            if np.linalg.norm(plan_xy[index] - plan_xy[kept[-1]]) >= spacing - 1e-9:
                kept.append(index)
        if len(kept) > 2 and np.linalg.norm(plan_xy[kept[-1]] - plan_xy[kept[0]]) < spacing - 1e-9:
            kept.pop()
        for index in kept:
            i, j = ring[index] + lo
            toward = grid.origin[:2] + res * (np.array([nearest[0][tuple(ring[index])],
                                                        nearest[1][tuple(ring[index])]]) + lo + 0.5)
            yaw = float(np.arctan2(*(toward - plan_xy[index])[::-1]))
            column = ~safe.blocked[i, j] & reach[i, j]
            inside = (heights >= pile.bottom) & (heights <= pile.top)
            runs, count = ndimage.label(column & inside)
            for run in range(1, count + 1):
                layers = np.flatnonzero(runs == run)
                ends = np.round([[*plan_xy[index], heights[layers[-1]]], [*plan_xy[index], heights[layers[0]]]], 6)
                if not safe.segment_free(ends[0], ends[1]):
                    continue
                candidate = Pass("column", ends, yaw, 0.0, pile.number, toward, np.empty(0, np.int64))
                sees, frames = scorer.sees(candidate.samples(), yaw, 0.0)
                framed.append(frames)
                if len(sees):
                    passes.append(Pass("column", ends, yaw, 0.0, pile.number, toward, sees))
    return passes, _union(framed)


def deck_passes(safe: SafeMap, structure: Structure, scorer: Scorer, reach: np.ndarray,
                overlap: float) -> tuple[list[Pass], np.ndarray]:
    """Deck lanes (see the module notes), and the elements any of them framed."""
    grid = safe.grid
    res = grid.resolution
    if not structure.deck.any():
        return [], np.empty(0, np.int64)
    underside_layer = int(np.median(np.argmax(structure.deck, axis=2)[structure.deck.any(axis=2)]))
    underside = grid.origin[2] + res * underside_layer
    cover = structure.deck.any(axis=2)
    ys = np.flatnonzero(cover.any(axis=0))
    passes, framed = [], []
    for depth in DECK_STANDOFFS:
        k = int(np.floor((underside - depth - grid.origin[2]) / res))
        if k < 0 or grid.origin[2] + res * (k + 0.5) > underside - safe.clearance:
            continue
        z = grid.origin[2] + res * (k + 0.5)
        step = max(1, int(round(lane_spacing(scorer.camera, underside - z, overlap) / res / 2)))
        for j in range(int(ys[0]), int(ys[-1]) + 1, step):
            open_ = ~safe.blocked[:, j, k] & reach[:, j, k] & cover[:, j]
            runs, count = ndimage.label(open_)
            for run in range(1, count + 1):
                cells = np.flatnonzero(runs == run)
                if len(cells) < 2:
                    continue
                y = grid.origin[1] + res * (j + 0.5)
                ends = np.round([[grid.origin[0] + res * (cells[0] + 0.5), y, z],
                                 [grid.origin[0] + res * (cells[-1] + 0.5), y, z]], 6)
                if not safe.segment_free(ends[0], ends[1]):
                    continue
                sees, frames = scorer.sees(Pass("deck", ends, 0.0, np.pi / 2, DECK, ends[1, :2],
                                                np.empty(0, np.int64)).samples(), 0.0, np.pi / 2)
                framed.append(frames)
                if len(sees):
                    passes.append(Pass("deck", ends, 0.0, np.pi / 2, DECK, ends[1, :2], sees))
    return passes, _union(framed)


def still_passes(positions: np.ndarray, yaw: np.ndarray, tilt: np.ndarray, sees: list) -> list[Pass]:
    """Held stills at candidate viewpoints (:func:`~pierguard.inspection.viewpoints.candidates`), as passes of one
    point."""
    return [Pass("still", p[None], float(y), float(t), -9, p[:2], np.asarray(s, dtype=np.int64))
            for p, y, t, s in zip(positions, yaw, tilt, sees) if len(s)]


def _union(parts: list[np.ndarray]) -> np.ndarray:
    return np.unique(np.concatenate(parts)) if parts else np.empty(0, np.int64)


def offer(safe: SafeMap, structure: Structure, surface: Surface, camera: Camera, reach: np.ndarray, standoff: float,
          overlap: float, progress: Progress | None = None) -> tuple[list[Pass], np.ndarray]:
    """Every candidate video pass (columns, then deck lanes) and the elements framed by any of them."""
    scorer = Scorer(safe, surface, camera)
    if progress is not None:
        progress("passes", 0, 2)
    columns, framed_c = column_passes(safe, structure, scorer, reach, standoff, overlap)
    if progress is not None:
        progress("passes", 1, 2)
    decks, framed_d = deck_passes(safe, structure, scorer, reach, overlap)
    if progress is not None:
        progress("passes", 2, 2)
    return columns + decks, _union([framed_c, framed_d])
