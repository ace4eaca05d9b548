"""Lowering 3-D convolutions to 2-D ones over depth slices computes the same function."""

import numpy as np
import onnx
import onnxruntime as ort
import pytest
import torch
from onnx import TensorProto, helper, numpy_helper

from pierguard.heuristic.export import export_onnx
from pierguard.heuristic.lowering import LOWERING, lower
from pierguard.heuristic.network import build_network
from pierguard.heuristic.runtime import MODEL_FORMAT, HeuristicModel, shipped_model

from tiny import unlowered_export


def _run(model: onnx.ModelProto, feeds: dict) -> np.ndarray:
    options = ort.SessionOptions()
    options.log_severity_level = 4
    return ort.InferenceSession(model.SerializeToString(), options, providers=["CPUExecutionProvider"]).run(None, feeds)[0]


def _cubic_convs(model: onnx.ModelProto) -> int:
    weights = {i.name: list(i.dims) for i in model.graph.initializer}
    return sum(n.op_type == "Conv" and weights.get(n.input[1], [])[2:] == [3, 3, 3] for n in model.graph.node)


def _one_conv(shape, c_out, *, stride=1, dilation=1, pads=None, group=1, bias=True, seed=0):
    rng = np.random.default_rng(seed)
    c_in = shape[1]
    weight = rng.standard_normal((c_out, c_in // group, 3, 3, 3)).astype(np.float32)
    inputs = ["x", "w"] + (["b"] if bias else [])
    constants = [numpy_helper.from_array(weight, "w")]
    if bias:
        constants.append(numpy_helper.from_array(rng.standard_normal(c_out).astype(np.float32), "b"))
    node = helper.make_node("Conv", inputs, ["y"], kernel_shape=[3, 3, 3], strides=[stride] * 3, dilations=[dilation] * 3,
                            pads=pads or [dilation] * 6, group=group)
    graph = helper.make_graph([node], "one", [helper.make_tensor_value_info("x", TensorProto.FLOAT, ["n", *shape[1:]])],
                              [helper.make_tensor_value_info("y", TensorProto.FLOAT, None)], constants)
    return helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])


@pytest.mark.parametrize("shape, c_out, stride, dilation, bias", [
    ((2, 3, 8, 6, 5), 4, 1, 1, True),
    ((2, 3, 8, 6, 5), 4, 2, 1, False),
    ((1, 5, 7, 9, 4), 2, 2, 1, True),
    ((3, 2, 9, 5, 6), 3, 1, 2, True),
    ((1, 4, 12, 8, 8), 6, 1, 4, True),
    ((1, 1, 3, 4, 4), 2, 1, 4, True),
    ((1, 3, 10, 7, 6), 4, 2, 2, True),
    ((2, 2, 11, 7, 7), 3, 3, 1, True),
    ((1, 2, 2, 5, 5), 3, 3, 2, False),
])
def test_a_lowered_convolution_equals_the_3d_one(shape, c_out, stride, dilation, bias):
    model = _one_conv(shape, c_out, stride=stride, dilation=dilation, bias=bias)
    lowered = lower(model)
    assert _cubic_convs(model) == 1 and _cubic_convs(lowered) == 0
    assert {p.key: p.value for p in lowered.metadata_props} == {"lowering": LOWERING}
    x = np.random.default_rng(1).standard_normal(shape).astype(np.float32)
    expected = _run(model, {"x": x})
    got = _run(lowered, {"x": x})
    assert got.shape == expected.shape
    np.testing.assert_allclose(got, expected, atol=2e-5, rtol=1e-5)


@pytest.mark.parametrize("change", [{"group": 3}, {"pads": [1, 1, 1, 0, 0, 0]}, {"dilation": 2, "pads": [1] * 6}])
def test_convolutions_it_cannot_lower_are_kept(change):
    model = _one_conv((1, 3, 6, 6, 6), 3, **change)
    lowered = lower(model)
    assert _cubic_convs(lowered) == 1 and [n.op_type for n in lowered.graph.node] == ["Conv"]


@pytest.fixture(scope="module")
def trained_like_net():
    """A small network with non-trivial batch-norm statistics and attention, as after training."""
    torch.manual_seed(3)
    net = build_network(grid=16, base_channels=4, attention_strides=(8, 4))
    with torch.no_grad():
        for module in net.modules():
            if isinstance(module, torch.nn.BatchNorm3d):
                module.running_mean.uniform_(-0.5, 0.5)
                module.running_var.uniform_(0.5, 2.0)
                module.weight.uniform_(0.5, 1.5)
                module.bias.uniform_(-0.2, 0.2)
        for attend in net.attend.values():
            attend.gamma.fill_(0.7)
    return net.eval()


def test_the_lowered_network_equals_the_exported_one(trained_like_net):
    model = unlowered_export(trained_like_net)
    lowered = lower(model)
    assert _cubic_convs(model) == 11 and _cubic_convs(lowered) == 0
    rng = np.random.default_rng(0)
    feeds = {"e1": rng.random((3, 1, 16, 16, 16), dtype=np.float32),
             "e2": (rng.random((3, 1, 16, 16, 16)) < 0.3).astype(np.float32)}
    np.testing.assert_allclose(_run(lowered, feeds), _run(model, feeds), atol=1e-5)
    with torch.no_grad():
        expected = torch.sigmoid(trained_like_net(torch.from_numpy(feeds["e1"]), torch.from_numpy(feeds["e2"]))).numpy()
    np.testing.assert_allclose(_run(lowered, feeds), expected, atol=1e-5)


def test_export_writes_a_lowered_model(trained_like_net, tmp_path):
    path = export_onnx(trained_like_net, tmp_path / "m.onnx", {"threshold": 0.5})
    model = HeuristicModel(path)
    assert model.metadata["lowering"] == LOWERING and model.metadata["format"] == MODEL_FORMAT
    assert _cubic_convs(onnx.load(path)) == 0


def test_the_shipped_model_is_lowered():
    assert shipped_model().metadata["lowering"] == LOWERING
