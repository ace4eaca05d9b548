"""Every registered fault kind leaves a run as it was before its start time and changes it from then on."""

import numpy as np
import pytest
from sim.worlds import ROUTE, pier

from pierguard.errors import PierGuardError
from pierguard.sim import Fault, Route, simulate
from pierguard.sim.faults import FAULTS, Effects, FaultKind, fault_effects

START = 3.0


@pytest.fixture(scope="module")
def world():
    grid = pier()
    return grid, simulate(grid, Route(ROUTE, clearance=0.5), rng=3, max_time=12.0)


@pytest.mark.parametrize("kind", list(FAULTS))
def test_every_fault_kind_changes_the_run_from_its_start_time(world, kind):
    grid, calm = world
    run = simulate(grid, Route(ROUTE, clearance=0.5), faults=(Fault(kind, START),), rng=3, max_time=12.0)
    before = min(np.searchsorted(calm.time, START), np.searchsorted(run.time, START))
    np.testing.assert_array_equal(run.state[:before], calm.state[:before])
    n = min(len(run.time), len(calm.time))
    changed = len(run.time) != len(calm.time) or not np.array_equal(run.state[:n], calm.state[:n])
    assert changed and any(e.kind == f"trigger:{FAULTS[kind].trigger}" for e in run.events)
    assert all(e.time >= START for e in run.events if e.kind.startswith("trigger:"))


def test_each_kind_is_one_entry_with_its_effect():
    effects = fault_effects((Fault("attitude", 1.0), Fault("imu-nan", 2.0), Fault("comm-loss", 3.0)))
    assert effects.sensors == {"imu": ("nan", 2.0)} and effects.comm_loss == 3.0
    assert effects.wrench(0.5).tolist() == [0.0] * 6 and effects.wrench(1.5)[3] > 0
    lights_out = FaultKind("lights-out", "the topside loses power", "comm-loss",
                           lambda e, start: setattr(e, "comm_loss", start))
    with FAULTS.temporarily(lights_out):
        assert Fault.parse("lights-out@4").trigger == "comm-loss"
        assert fault_effects((Fault("lights-out", 4.0),)).comm_loss == 4.0
    with pytest.raises(PierGuardError, match="KIND one of comm-loss, attitude"):
        Fault.parse("lights-out@4")
    assert isinstance(fault_effects(()), Effects)


def test_a_kind_registered_anew_is_read_anew():
    first = FaultKind("lights-out", "the topside loses power", "comm-loss", lambda e, start: setattr(e, "comm_loss", 1.0))
    later = FaultKind("lights-out", "the topside loses power", "comm-loss", lambda e, start: setattr(e, "comm_loss", 100.0))
    with FAULTS.temporarily(first):
        assert fault_effects((Fault("lights-out", 0.0),)).comm_loss == 1.0
    with FAULTS.temporarily(later):
        assert fault_effects((Fault("lights-out", 0.0),)).comm_loss == 100.0
