"""Coverage as the pier owner reads it: against all target surface, per pile and per depth band, with what the camera
could reach at the clearance beside it.

Every share here is over *all* target elements of its kind (never only over those some
viewpoint could see): ``seen`` is what the mission's camera poses see, ``reachable``
what any candidate pose at the clearance sees. A pile's depth bands are thirds of its
exposed shaft, from its mudline to its top: ``mudline``, ``mid-water``, ``deck``.
"""

from __future__ import annotations

import numpy as np

from pierguard.inspection.structure import Structure
from pierguard.inspection.targets import BRACE, DECK, Surface

BANDS = ("mudline", "mid-water", "deck")
"""Depth bands of a pile's shaft, bottom to top."""


def pile_bands(surface: Surface, structure: Structure) -> np.ndarray:
    """Band index (n,) of each pile element (0 mudline, 1 mid-water, 2 deck), -1 for elements of no pile."""
    bands = np.full(len(surface), -1, dtype=np.int64)
    for pile in structure.piles:
        mine = surface.owner == pile.number
        if not mine.any():
            continue
        share = (surface.centres[mine, 2] - pile.bottom) / max(pile.top - pile.bottom, 1e-9)
        bands[mine] = np.clip((share * 3).astype(np.int64), 0, 2)
    return bands


def _share(mask: np.ndarray, seen: np.ndarray, reachable: np.ndarray) -> dict:
    total = int(np.count_nonzero(mask))
    return {"elements": total, "seen": round(float(np.count_nonzero(seen & mask) / max(total, 1)), 5),
            "reachable": round(float(np.count_nonzero(reachable & mask) / max(total, 1)), 5)}


def coverage_report(surface: Surface, structure: Structure | None, seen: np.ndarray, reachable: np.ndarray) -> dict:
    """Shares seen and reachable (see the module notes): ``all``, ``pile_surface``, ``deck_underside``, ``braces``,
    ``bands`` (pile surface per band), ``piles`` (one row per pile) and ``worst_pile``."""
    seen, reachable = np.asarray(seen, dtype=bool), np.asarray(reachable, dtype=bool)
    piles = surface.owner >= 0
    report = {"all": _share(np.ones(len(surface), dtype=bool), seen, reachable),
              "pile_surface": _share(piles, seen, reachable),
              "deck_underside": _share(surface.owner == DECK, seen, reachable),
              "braces": _share(surface.owner == BRACE, seen, reachable)}
    if structure is None:
        return report
    bands = pile_bands(surface, structure)
    report["bands"] = {name: _share(bands == index, seen, reachable) for index, name in enumerate(BANDS)}
    rows = []
    for pile in structure.piles:
        row = {"number": pile.number, "x": round(float(pile.centre[0]), 3), "y": round(float(pile.centre[1]), 3),
               **_share(surface.owner == pile.number, seen, reachable)}
        row["bands"] = [round(float(np.count_nonzero(seen & (bands == b) & (surface.owner == pile.number))
                                    / max(np.count_nonzero((bands == b) & (surface.owner == pile.number)), 1)), 5)
                        for b in range(3)]
        rows.append(row)
    report["piles"] = rows
    counted = [r for r in rows if r["elements"]]
    if counted:
        worst = min(counted, key=lambda r: (r["seen"], r["number"]))
        report["worst_pile"] = {"number": worst["number"], "seen": worst["seen"], "reachable": worst["reachable"]}
    return report
