"""From a predicted probability volume to the region a planner samples, and its quality.

The network's probability ``p`` is resampled to the map (see
:mod:`pierguard.heuristic.encoding`). The heuristic region is ``p >= threshold``
within the inflated free space, plus the start and goal voxels; the region planners
sample it in proportion to ``p`` (:class:`pierguard.sampling.samplers.RegionSampler`),
and their share ``mu`` of uniform samples covers what it misses.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from scipy import ndimage

from pierguard.world.arrays import network_index

DEFAULT_THRESHOLD = 0.5
"""Probability from which a voxel belongs to the heuristic region."""

_CUBE = np.ones((3, 3, 3), dtype=bool)


def region_mask(probability: np.ndarray, blocked: np.ndarray, start: np.ndarray, goal: np.ndarray,
                threshold: float = DEFAULT_THRESHOLD) -> np.ndarray:
    """Boolean region (nx, ny, nz): ``probability >= threshold`` and free, with voxels ``start`` and ``goal``."""
    mask = (probability >= threshold) & ~blocked
    mask[tuple(np.asarray(start, dtype=np.int64))] = True
    mask[tuple(np.asarray(goal, dtype=np.int64))] = True
    return mask


def region_volume(probability: np.ndarray, blocked: np.ndarray, start: np.ndarray, goal: np.ndarray,
                  threshold: float = DEFAULT_THRESHOLD) -> np.ndarray:
    """Sampling weights (nx, ny, nz) float64: ``probability`` inside :func:`region_mask`, else 0."""
    mask = region_mask(probability, blocked, start, goal, threshold)
    return np.where(mask, np.maximum(probability, threshold), 0.0)


def network_volume(network: np.ndarray, blocked: np.ndarray, start: np.ndarray, goal: np.ndarray,
                   threshold: float = DEFAULT_THRESHOLD) -> np.ndarray:
    """:func:`region_volume` of a network's output (g, g, g) read back at each voxel of ``blocked`` (nx, ny, nz).

    The same float32 volume as ``region_volume(resample_nearest(network, blocked.shape), ...)``
    in one pass over the map, without the resampled probability and the mask in between.
    """
    network = np.ascontiguousarray(network, dtype=np.float32)
    index = [network_index(np.arange(n), n, g) for n, g in zip(blocked.shape, network.shape)]
    out = np.empty(blocked.shape, np.float32)
    _network_volume(network, blocked, *index, np.float32(threshold), out)
    for end in (start, goal):
        voxel = tuple(np.asarray(end, dtype=np.int64))
        out[voxel] = max(network[tuple(i[v] for i, v in zip(index, voxel))], np.float32(threshold))
    return out


@njit(cache=True, nogil=True)
def _network_volume(network, blocked, index0, index1, index2, threshold, out):
    """``out[a, b, c]`` = ``p = network[index0[a], index1[b], index2[c]]`` where ``p >= threshold`` and the voxel
    is free, else 0."""
    zero = np.float32(0.0)
    for a in range(out.shape[0]):
        for b in range(out.shape[1]):
            row = network[index0[a], index1[b]]
            for c in range(out.shape[2]):
                p = row[index2[c]]
                out[a, b, c] = p if p >= threshold and not blocked[a, b, c] else zero


def connected(mask: np.ndarray, start: np.ndarray, goal: np.ndarray) -> bool:
    """Whether ``mask`` holds a 26-connected voxel path from ``start`` to ``goal`` (the paper's connectivity)."""
    labels, _ = ndimage.label(mask, structure=_CUBE)
    a = labels[tuple(np.asarray(start, dtype=np.int64))]
    return bool(a) and a == labels[tuple(np.asarray(goal, dtype=np.int64))]


def iou(mask: np.ndarray, truth: np.ndarray) -> float:
    """Intersection over union of two boolean volumes (1 when both are empty)."""
    union = np.count_nonzero(mask | truth)
    return 1.0 if union == 0 else np.count_nonzero(mask & truth) / union


def recall(mask: np.ndarray, path: np.ndarray) -> float:
    """Share of the voxels of ``path`` (k, 3) inside ``mask``."""
    path = np.asarray(path, dtype=np.int64)
    return float(mask[tuple(path.T)].mean()) if len(path) else 1.0


def region_scores(mask: np.ndarray, truth: np.ndarray, path: np.ndarray, start: np.ndarray, goal: np.ndarray) -> dict:
    """How well a region ``mask`` serves one labelled problem: ``connectivity`` (0 or 1), ``iou`` with the
    label ``truth``, ``recall`` of the A* voxel ``path`` and the number of ``region_voxels``."""
    return {"connectivity": float(connected(mask, start, goal)), "iou": iou(mask, truth), "recall": recall(mask, path),
            "region_voxels": int(mask.sum())}
