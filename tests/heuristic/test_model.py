import hashlib
from importlib import resources

import numpy as np
import onnx
import pytest
import torch

from pierguard.heuristic import runtime
from pierguard.heuristic.export import export_onnx
from pierguard.heuristic.network import build_network
from pierguard.heuristic.runtime import MODEL_FORMAT, HeuristicModel, ModelError, shipped_card, shipped_model
from pierguard.problems.generate import sample_problems
from pierguard.world import scenes


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    torch.manual_seed(1)
    net = build_network(grid=16, base_channels=2, attention_strides=(8,))
    path = export_onnx(net, tmp_path_factory.mktemp("model") / "m.onnx", {"threshold": 0.5, "loss": "total"})
    return net.eval(), path


def test_runtime_matches_torch(exported):
    net, path = exported
    model = HeuristicModel(path)
    assert model.grid == 16 and model.metadata["format"] == MODEL_FORMAT and model.metadata["loss"] == "total"
    rng = np.random.default_rng(0)
    e1, e2 = rng.random((2, 3, 1, 16, 16, 16), dtype=np.float32)
    with torch.no_grad():
        expected = torch.sigmoid(net(torch.from_numpy(e1), torch.from_numpy(e2))).numpy()
    np.testing.assert_allclose(model.run(e1, e2), expected, atol=1e-5)


def test_heuristic_on_a_map_of_another_shape(exported):
    _, path = exported
    grid = scenes.map1(3, shape=(24, 20, 10))
    problem = sample_problems(grid, 1, 0)[0]
    volume = HeuristicModel(path).heuristic(problem)
    assert volume.shape == (24, 20, 10)
    assert not volume[problem.checker.blocked].any()
    start = grid.world_to_index(problem.start)
    assert volume[tuple(start)] >= 0.5


def test_truncated_model_is_refused(exported, tmp_path):
    _, path = exported
    bad = tmp_path / "cut.onnx"
    bad.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])
    with pytest.raises(ModelError, match="truncated or corrupt"):
        HeuristicModel(bad)
    with pytest.raises(ModelError, match="cannot read"):
        HeuristicModel(tmp_path / "absent.onnx")


@pytest.mark.parametrize("change, message", [
    ({"format": "other"}, "not a PierGuard heuristic model"),
    ({"version": "99"}, "format version 99"),
    ({"grid": "32"}, "do not match its declared 32"),
])
def test_mismatched_models_are_refused(exported, tmp_path, change, message):
    _, path = exported
    model = onnx.load(path)
    props = {p.key: p.value for p in model.metadata_props}
    props.update(change)
    del model.metadata_props[:]
    onnx.helper.set_model_props(model, props)
    bad = tmp_path / "bad.onnx"
    onnx.save(model, bad)
    with pytest.raises(ModelError, match=message):
        HeuristicModel(bad)


def test_shipped_model_matches_its_card(monkeypatch):
    card = shipped_card()
    data = resources.files("pierguard.heuristic.models").joinpath(runtime.SHIPPED_MODEL).read_bytes()
    assert hashlib.sha256(data).hexdigest() == card["sha256"]
    model = shipped_model()
    assert model.grid == card["network"]["grid"] == 32
    assert model.metadata["loss"] == "total"
    monkeypatch.setattr(runtime, "shipped_card", lambda kind="whole-map": {**card, "sha256": "0" * 64})
    with pytest.raises(ModelError, match="does not match its card"):
        shipped_model()


def test_the_shipped_tile_model_matches_its_card_and_reads_maps_larger_than_a_tile():
    from pierguard.heuristic.runtime import ShippedHeuristic, shipped_model
    from pierguard.heuristic.tiles import TILE
    from pierguard.problems.problem import Problem
    from pierguard.world.grid import OccupancyGrid

    card = shipped_card("tiles")
    data = resources.files("pierguard.heuristic.models").joinpath(runtime.TILE_MODEL).read_bytes()
    assert hashlib.sha256(data).hexdigest() == card["sha256"] and card["kind"] == "tiles"
    assert all(f.endswith("_tiles") for f in card["data"]["spec"]["families"])
    tiles, whole, both = shipped_model(kind="tiles"), shipped_model(), ShippedHeuristic()
    hall = np.zeros((3 * TILE, 20, 12), bool)
    hall[TILE:TILE + 2, :, :6] = True  # a wall to pass over
    problem = Problem(OccupancyGrid(hall, 0.5), (2.0, 5.0, 3.0), (93.0, 5.0, 3.0), 0.5).validate()
    assert np.array_equal(np.asarray(both(problem)), np.asarray(tiles.heuristic(problem)))
    small = Problem(OccupancyGrid(hall[:TILE], 0.5), (2.0, 5.0, 3.0), (30.0, 5.0, 3.0), 0.5).validate()
    assert np.array_equal(both(small), whole.whole_map(small))  # within one tile: the paper's network, whole
    with pytest.raises(ModelError, match="no shipped model of kind"):
        shipped_model(kind="nonsense")
