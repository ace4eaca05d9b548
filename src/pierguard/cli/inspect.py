"""The ``inspect`` command: an inspection mission for a map (coverage tour, figure-eight or lawnmower)."""

from __future__ import annotations

import json
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer

from pierguard.cli.common import (
    ClearanceOpt,
    bar_callback,
    clearance_of,
    compiling_notice,
    jobs_option,
    out,
    output_file,
    progress_bar,
)
from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.fileio import atomic_write_text, require_file
from pierguard.heuristic.resolve import heuristic_source
from pierguard.heuristic.runtime import ModelError
from pierguard.inspection.camera import Camera
from pierguard.inspection.join import PlannedJoin
from pierguard.inspection.patterns import PATTERNS
from pierguard.inspection.structure import find_structure
from pierguard.inspection.survey import (
    DEFAULT_COVERAGE,
    DEFAULT_OVERLAP,
    DEFAULT_SPEED,
    DEFAULT_STANDOFF,
    MODES,
    default_launch,
)
from pierguard.inspection.targets import Surface, box_targets, default_targets, mask_targets, pile_targets
from pierguard.mission.plan_io import plan_record
from pierguard.planners.registry import MODEL_FREE
from pierguard.problems.problem import Problem
from pierguard.sim.flight import fly_mission
from pierguard.sim.guidance import MAX_SPEED
from pierguard.world.io import load_map

Pattern = Enum("Pattern", {name.replace("-", "_"): name for name in PATTERNS}, type=str)


def _joiner() -> PlannedJoin:
    """Segments joined by pierguard with the shipped model's region, or by the model-free recipe without it."""
    try:
        return PlannedJoin("pierguard", heuristic_source("model"))
    except ModelError as exc:
        out.print(f"The heuristic model cannot be used ({exc}): segments are planned with {MODEL_FREE}.")
        return PlannedJoin(MODEL_FREE)


def inspect(
    map_path: Annotated[Path, typer.Argument(help="Map file (.npz or .3dmap).")],
    output: Annotated[Optional[Path], typer.Option("-o", "--output", help="Mission JSON to write (required unless --list-piles).")] = None,
    pattern: Annotated[Pattern, typer.Option("--pattern", help="; ".join(f"{s.name}: {s.description}" for s in PATTERNS.values())
                                                               + " (default coverage).")] = Pattern.coverage,
    mode: Annotated[str, typer.Option("--mode", help=f"Coverage missions: {' or '.join(MODES)} (stop-and-shoot only).")] = "video",
    coverage: Annotated[float, typer.Option(help="Share of the reachable target surface to see.")] = DEFAULT_COVERAGE,
    standoff: Annotated[float, typer.Option("--standoff", help="Distance of video passes (and patterns) from the pile's surface, m.")] = DEFAULT_STANDOFF,
    overlap: Annotated[float, typer.Option(help="Share of a pass's camera footprint its neighbour's overlaps.")] = DEFAULT_OVERLAP,
    speed: Annotated[float, typer.Option(help="Speed along passes and transfers, m/s.")] = DEFAULT_SPEED,
    camera_file: Annotated[Optional[Path], typer.Option("--camera", help="Camera TOML (horizontal_fov, vertical_fov, min_range, max_range, max_incidence).")] = None,
    launch: Annotated[Optional[tuple[float, float, float]], typer.Option("--launch", help="Launch and recovery point X Y Z (default: open water nearest the map origin).")] = None,
    piles: Annotated[Optional[tuple[int, int]], typer.Option("--piles", help="Two pile numbers (see --list-piles) for figure-eight and lawnmower.")] = None,
    depths: Annotated[Optional[list[float]], typer.Option("--depth", help="Depth of a pattern pass, metres below the water surface (repeatable; default: mid water, lawnmower three levels).")] = None,
    targets: Annotated[Optional[Path], typer.Option("--targets", help="Boolean .npy mask of the blocked voxels to inspect.")] = None,
    pile: Annotated[Optional[list[str]], typer.Option("--pile", help="Inspect the pile at 'X,Y,RADIUS' metres (repeatable).")] = None,
    box: Annotated[Optional[tuple[float, float, float, float, float, float]], typer.Option("--box", help="Inspect structures inside X0 Y0 Z0 X1 Y1 Z1.")] = None,
    list_piles: Annotated[bool, typer.Option("--list-piles", help="Print the piles found in the map (position, height, room around each) and stop.")] = False,
    clearance: ClearanceOpt = None,
    seed: Annotated[int, typer.Option(min=0, help="Seed of the still-viewpoint sampling.")] = 0,
    jobs: Annotated[int, typer.Option(help="Processes planning tour segments (0: all cores).")] = 0,
    fly: Annotated[bool, typer.Option("--fly/--no-fly", help="Fly the mission once in the simulator (still water, as "
                                                             "ArduSub runs its items) and report its flight time, "
                                                             "energy and battery.")] = True,
) -> None:
    """Plan an inspection mission: video passes that see every pile and the deck underside, in a short safe tour."""
    grid = load_map(map_path)
    structure = find_structure(grid)
    if list_piles:
        _list_piles(grid, structure)
        return
    if output is None:
        raise PierGuardError("give -o MISSION.json for the mission")
    if output.suffix.lower() != ".json":
        raise PierGuardError(f"{output}: the mission is a .json file")
    output_file(output, map_path, camera_file, targets)
    if not (np.isfinite(speed) and 0 < speed <= MAX_SPEED):
        raise PierGuardError(f"--speed must lie in (0, {MAX_SPEED:g}] m/s, got {speed:g}")
    if PATTERNS[pattern.value].needs_piles and piles is None:
        raise PierGuardError(f"--pattern {pattern.value} needs --piles P Q (numbers from --list-piles)")
    clearance_m, source = clearance_of(grid, clearance)
    camera = _camera(camera_file, clearance_m)
    surface = _surface(grid, structure, targets, pile, box)
    safe = SafeMap(grid, clearance_m)
    start = np.array(launch, dtype=np.float64) if launch is not None else default_launch(safe)
    Problem.on(safe, start, start).validate()
    compiling_notice()
    join = _joiner()
    with progress_bar() as bar:
        result = PATTERNS[pattern.value].build(safe, surface, structure, piles=piles, camera=camera, launch=start,
                                               join=join, mode=mode, coverage=coverage, standoff=standoff,
                                               overlap=overlap, speed=speed, depths=depths, rng=seed,
                                               jobs=jobs_option(jobs), progress=bar_callback(bar))
    document = {**result.to_document(), "pattern": pattern.value, "speed": speed,
                **plan_record(grid, start, start, clearance_m, source, str(map_path))}
    if fly:
        with progress_bar() as bar:
            document["flight"] = fly_mission(grid, document, progress=bar_callback(bar))
    atomic_write_text(output, json.dumps(document, indent=1) + "\n")
    _summary(result, pattern.value)
    if fly:
        _flight_summary(document["flight"])
    out.print(f"wrote {output}")


def _camera(path: Path | None, clearance: float) -> Camera:
    """The camera of ``--camera`` (or the default), refused when it cannot see past the clearance."""
    camera = Camera.from_toml(path) if path is not None else Camera()
    if camera.max_range <= clearance:
        raise PierGuardError(f"the camera's range ({camera.max_range:g} m) does not reach past the {clearance:g} m "
                             "clearance: it could never see a surface")
    return camera


def _surface(grid, structure, targets: Path | None, pile: list[str] | None, box) -> Surface:
    """The target surface that at most one of ``--targets``, ``--pile`` and ``--box`` names (default: the structure)."""
    chosen = [o for o, given in (("--targets", targets), ("--pile", pile), ("--box", box)) if given]
    if len(chosen) > 1:
        raise PierGuardError(f"give one of --targets, --pile and --box, not {' and '.join(chosen)}")
    if targets is not None:
        return mask_targets(grid, _mask(targets))
    if pile:
        return pile_targets(grid, np.array([_pile(text) for text in pile]))
    if box is not None:
        return box_targets(grid, np.array(box))
    return default_targets(grid, structure)


def _list_piles(grid, structure) -> None:
    if not structure.piles:
        out.print("no piles found (columns from the seabed to the deck or the surface)")
    for p in structure.piles:
        out.print(f"{p.number}: {p.kind} at x {p.centre[0]:.2f} m, y {p.centre[1]:.2f} m; radius {p.radius:.2f} m "
                  f"(reach {p.reach:.2f} m); from {grid.surface_z - p.bottom:.2f} to {grid.surface_z - p.top:.2f} m "
                  f"deep ({p.top - p.bottom:.2f} m of shaft); room around it {p.room:.2f} m")
    rejected = structure.rejected
    out.print(f"{len(structure.piles)} piles and walls; left out: {rejected['seagrass']} seagrass, "
              f"{rejected['clutter']} clutter, {rejected['land']} land")


def _summary(result, pattern: str) -> None:
    report = result.report
    c = report["coverage"]
    out.print(f"{pattern}: {report['passes']} video passes ({report['video_m']:.0f} m), {report['stills']} stills, "
              f"{report['waypoint_count']} waypoints, {report['length_m']:.0f} m")
    out.print(f"seen of all target surface: {100 * c['all']['seen']:.1f} % (reachable at the clearance "
              f"{100 * c['all']['reachable']:.1f} %); piles {100 * c['pile_surface']['seen']:.1f} %, deck underside "
              f"{100 * c['deck_underside']['seen']:.1f} %, braces {100 * c['braces']['seen']:.1f} %")
    if "bands" in c:
        bands = ", ".join(f"{name} {100 * v['seen']:.1f} %" for name, v in c["bands"].items())
        out.print(f"pile surface by depth: {bands}")
    if "worst_pile" in c:
        worst = c["worst_pile"]
        out.print(f"least seen pile: {worst['number']} at {100 * worst['seen']:.1f} % (reachable {100 * worst['reachable']:.1f} %)")
    if "lower_bound_m" in report:
        out.print(f"tour {report['length_m']:.0f} m: {report['length_over_bound']:.3f}x the lower bound "
                  f"({report['lower_bound_m']:.0f} m); estimated {report['flight_time_estimate_min']:.0f} min at "
                  f"{report['speed']:g} m/s; planned in {report['planning_s']:.1f} s")


def _flight_summary(flight: dict) -> None:
    out.print(f"flown in the simulator: {flight['flight_min']:.1f} min ({flight['outcome']}), {flight['stills']} stills, "
              f"{flight['video_s'] / 60:.1f} min of video; battery {flight['battery_energy_wh']:.0f} Wh, "
              f"{100 * flight['battery_charge_end']:.0f} % left"
              + ("; it draws into the pack's reserve: fly the exported parts with a fresh pack as needed"
                 if flight["battery_exceeded"] else ""))
    if flight["hull_contact"] is not None:
        out.print(f"WARNING: the simulated hull touched an obstacle at {flight['hull_contact']['time']:.1f} s")


def _mask(path: Path) -> np.ndarray:
    path = require_file(path, "target mask")
    try:
        return np.load(path, allow_pickle=False)
    except (ValueError, OSError):
        raise PierGuardError(f"{path}: not a NumPy .npy array (pickled arrays are refused)") from None


def _pile(text: str) -> tuple[float, float, float]:
    try:
        x, y, radius = (float(v) for v in text.split(","))
    except ValueError:
        raise PierGuardError(f"--pile {text!r}: write X,Y,RADIUS in metres") from None
    return x, y, radius


COMMANDS = {"inspect": inspect}
