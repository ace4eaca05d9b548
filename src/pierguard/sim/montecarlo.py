"""How safe is the clearance: many seeded flights of one plan or mission, in parallel processes, and what they say.

Each run ``i`` draws, from the seed ``[seed, i]``, a mean horizontal current of uniform
direction and a speed uniform up to ``max_current``, the current's gusts, the sensors'
noise and the DVL's scale error; bottom-lock losses follow from where it flies. The
report (:func:`report`) gives the contact probability with its Clopper-Pearson 95 %
interval, the spread of each run's least hull clearance and largest position error,
and the clearance that would have kept every run clear: the planned clearance less the
least hull clearance seen (a vehicle that came ``d`` closer than planned would need
``d`` more), assuming the deviations do not depend on the clearance planned. A run that
touched ends at the contact, so how much closer it would have come is unknown: with
any contact that clearance is only a lower bound (``clearance_is_lower_bound``).

Finished runs are appended to ``runs.jsonl`` as they end, so an interrupted set resumes
where it stopped when run again with the same settings.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.fileio import atomic_write_text
from pierguard.limits import check_memory, max_memory_mb
from pierguard.sim.current import Current
from pierguard.workers import Workers
from pierguard.world.grid import OccupancyGrid

MAX_RUNS = 100_000
RUN_MEMORY = 400e6
"""bytes: an assumed peak of one simulated run's arrays and kernels, besides its map."""
KEEP = ("outcome", "duration_s", "position_error_rms_m", "position_error_max_m", "min_hull_clearance_m",
        "cross_track_max_m", "hull_contact", "failsafe", "battery_energy_wh", "dvl_lock_lost_share")

_WORKER: dict = {}


def check_runs(runs: int, max_current: float) -> None:
    """Refuse a run count outside 1..:data:`MAX_RUNS` or a current limit that is not a non-negative number."""
    if not 1 <= runs <= MAX_RUNS:
        raise PierGuardError(f"--runs {runs}: give 1 to {MAX_RUNS} runs")
    if not (np.isfinite(max_current) and max_current >= 0):
        raise PierGuardError(f"--max-current {max_current:g}: give a non-negative speed in m/s")


def _start(grid: OccupancyGrid, flight, options: dict) -> None:
    _WORKER.update(grid=grid, flight=flight, options=options)


def draw_current(seed: int, index: int, max_current: float) -> Current:
    """Run ``index``'s current: uniform direction in the horizontal plane, speed uniform in [0, max_current]."""
    rng = np.random.default_rng([seed, index, 1])
    angle, speed = rng.uniform(0.0, 2 * np.pi), rng.uniform(0.0, max_current)
    return Current((speed * np.cos(angle), speed * np.sin(angle), 0.0))


def fly_one(index: int) -> dict:
    """Run ``index`` of the set the worker was started with: the figures :data:`KEEP`, its seed and current."""
    from pierguard.sim.run import simulate

    grid, flight, options = _WORKER["grid"], _WORKER["flight"], _WORKER["options"]
    current = draw_current(options["seed"], index, options["max_current"])
    run = simulate(grid, flight.route, current=current, faults=options["faults"],
                   rng=np.random.default_rng([options["seed"], index, 2]), plan=flight.plan, radius=flight.radius,
                   navigation=options["navigation"], response=options["response"], parameters=options["parameters"])
    summary = run.summary()
    return {"index": index, "current": [round(v, 4) for v in current.mean], **{k: summary.get(k) for k in KEEP}}


def report(results: list[dict], clearance: float) -> dict:
    """JSON-ready figures of a set of runs (see the module notes)."""
    n = len(results)
    contacts = sum(r["hull_contact"] is not None for r in results)
    from scipy import stats  # here, not at the top: slow to import, and only this uses it

    low = 0.0 if contacts == 0 else float(stats.beta.ppf(0.025, contacts, n - contacts + 1))
    high = 1.0 if contacts == n else float(stats.beta.ppf(0.975, contacts + 1, n - contacts))
    clear = np.array([r["min_hull_clearance_m"] for r in results], dtype=float)
    error = np.array([r["position_error_max_m"] for r in results], dtype=float)

    def spread(values: np.ndarray) -> dict:
        return {"min": round(float(values.min()), 4), "p05": round(float(np.quantile(values, 0.05)), 4),
                "median": round(float(np.median(values)), 4), "p95": round(float(np.quantile(values, 0.95)), 4),
                "max": round(float(values.max()), 4)}

    outcomes: dict[str, int] = {}
    for r in results:
        outcomes[r["outcome"]] = outcomes.get(r["outcome"], 0) + 1
    return {"runs": n, "contact_probability": {"contacts": contacts, "estimate": round(contacts / n, 4),
                                               "interval_95": [round(low, 4), round(high, 4)]},
            "min_hull_clearance_m": spread(clear), "position_error_max_m": spread(error),
            "clearance_m": clearance, "clearance_for_every_run_m": round(clearance - float(clear.min()), 3),
            "clearance_is_lower_bound": contacts > 0, "outcomes": outcomes}


SCHEMA = 1
"""Bumped when a run's figures change meaning: rows of another schema are flown again."""


def _key(grid: OccupancyGrid, flight, options: dict) -> str:
    """What a finished run's row depends on: the map, the route and its flight plan, the settings."""
    digest = hashlib.sha256()
    digest.update(json.dumps({"schema": SCHEMA, "map": grid.fingerprint(), "speed": flight.route.speed,
                              "clearance": flight.route.clearance, "radius": flight.radius,
                              **{k: str(v) for k, v in options.items()}}, sort_keys=True).encode())
    for array in (flight.route.waypoints, flight.route.yaw):
        digest.update(b"-" if array is None else np.ascontiguousarray(array, dtype=np.float64).tobytes())
    plan = flight.plan
    if plan is not None:
        for array in (plan.targets, plan.hold, plan.tilt):
            digest.update(np.ascontiguousarray(array, dtype=np.float64).tobytes())
        digest.update(json.dumps([None if h is None else np.asarray(h, dtype=float).tolist() for h in plan.heading]
                                 + [list(map(str, e)) for e in plan.events]).encode())
    return digest.hexdigest()[:16]


def _finished(runs_file: Path, key: str) -> dict[int, dict]:
    done: dict[int, dict] = {}
    if runs_file.is_file():
        for line in runs_file.read_text().splitlines():
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line cut short by an interruption
            if row.get("key") == key:
                done[int(row["index"])] = row
    return done


def fly_runs(map_path, grid: OccupancyGrid, plan_path, flight, runs: int, *, seed: int, max_current: float,
             faults, navigation, response: str, parameters: dict, folder: Path, progress=None,
             jobs: int | None = None, ray: str | None = None) -> dict:
    """Fly ``runs`` seeded runs of ``flight`` on ``grid`` in parallel processes (or on Ray's workers,
    :class:`pierguard.workers.Workers`); write ``folder/summary.json`` (and ``runs.jsonl`` as they finish) and
    return the report."""
    from pierguard.sim.run import check_holdable

    check_holdable(Current((max_current, 0.0, 0.0)))
    per_run = RUN_MEMORY + grid.occupancy.nbytes * 3
    jobs = max(1, min(jobs or os.cpu_count() or 1, runs, int(max_memory_mb() * 1e6 // per_run)))
    check_memory(jobs * per_run, f"{jobs} parallel simulations")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    runs_file = folder / "runs.jsonl"
    options = {"seed": seed, "max_current": max_current, "faults": tuple(faults), "navigation": navigation,
               "response": response, "parameters": dict(parameters)}
    key = _key(grid, flight, options)
    done = _finished(runs_file, key)
    todo = [i for i in range(runs) if i not in done]
    if progress is not None:
        progress("simulate runs", len(done), runs)
    if todo:
        if runs_file.is_file() and runs_file.stat().st_size and not runs_file.read_bytes().endswith(b"\n"):
            with runs_file.open("a") as log:
                log.write("\n")  # end a line an interruption cut short, so the next row starts on its own
        with Workers(jobs, ray, spawn=True, initializer=_start, initargs=(grid, flight, options)) as workers, \
                runs_file.open("a") as log:
            for row in workers.imap_unordered(fly_one, todo):
                done[row["index"]] = row
                log.write(json.dumps({"key": key, **row}) + "\n")  # kept as each ends, in whatever order
                log.flush()
                if progress is not None:
                    progress("simulate runs", len(done), runs)
    results = [done[i] for i in range(runs)]
    summary = {"plan": str(plan_path), "map": str(map_path), **report(results, flight.route.clearance),
               "seed": seed, "max_current_ms": max_current, "navigation": navigation.to_dict(), "response": response,
               "faults": [str(f) for f in faults]}
    atomic_write_text(folder / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary
