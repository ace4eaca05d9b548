"""Rewrite an ONNX model's 3-D convolutions as 2-D convolutions over depth slices (``train`` extra: onnx).

onnxruntime's CPU provider runs 2-D convolutions in a blocked channel layout with
vector kernels, and 3-D ones by a generic unfold-and-multiply that is several times
slower for the few channels of the heuristic network. A 3x3x3 convolution with
stride ``s``, dilation ``d`` and padding ``d`` is a sum over its three depth taps:

    y[:, :, i] = sum_t conv2d_t(x[:, :, s i + (t - 1) d]),   t = 0, 1, 2,

with ``conv2d_t`` the 2-D convolution by the kernel's depth slice ``t`` and a
missing slice (outside the volume) counted as zero. The input slices a tap reads
are those of one residue ``r = (t - 1) d mod s``; :func:`lower` computes the taps of
each residue at once, as one 2-D convolution with ``c_out`` output channels per tap
over that residue's slices (every ``s``-th, from ``r``) stacked as a batch, then adds
the taps' shifted slices. With stride 1 this is one convolution of ``3 c_out``
channels over all slices; with stride 2 the centre tap reads the even slices and
the outer taps the odd ones, so no tap is computed for a slice it does not use.
The bias goes with the centre tap, which every output slice has. The result equals
the 3-D convolution up to float rounding. Other nodes are kept; transposes between
consecutive lowered nodes cancel in onnxruntime's graph optimiser.
"""

from __future__ import annotations

import numpy as np
import onnx
from onnx import helper, numpy_helper, shape_inference

LOWERING = "conv3d-as-depth-slices"
"""What a lowered model's ``lowering`` metadata entry says."""

_TO_SLICES = [0, 2, 1, 3, 4]
"""(N, C, D, H, W) <-> (N, D, C, H, W); the permutation is its own inverse."""


def _attributes(node: onnx.NodeProto) -> dict:
    return {a.name: helper.get_attribute_value(a) for a in node.attribute}


def _constants(graph: onnx.GraphProto) -> dict[str, np.ndarray]:
    """The graph's initialisers and the outputs of its ``Constant`` nodes that hold a tensor, by name."""
    found = {i.name: numpy_helper.to_array(i) for i in graph.initializer}
    for node in graph.node:
        if node.op_type == "Constant" and node.attribute and node.attribute[0].name == "value":
            found[node.output[0]] = numpy_helper.to_array(node.attribute[0].t)
    return found


def _lowerable(node: onnx.NodeProto, constants: dict, shapes: dict) -> bool:
    """A 3x3x3 ``Conv`` with constant weights and bias, one group, equal strides and dilations, padding = dilation."""
    if (node.op_type != "Conv" or any(name not in constants for name in node.input[1:] if name)
            or len(shapes.get(node.input[0], ())) != 5):
        return False
    a = _attributes(node)
    dilation, stride = a.get("dilations", [1, 1, 1]), a.get("strides", [1, 1, 1])
    return (list(a.get("kernel_shape", [])) == [3, 3, 3] and a.get("group", 1) == 1 and len(set(dilation)) == 1
            and len(set(stride)) == 1 and list(a.get("pads", [0] * 6)) == [dilation[0]] * 6
            and a.get("auto_pad", b"NOTSET") in (b"NOTSET", "NOTSET") and -1 not in shapes[node.input[0]][1:])


def _phases(depth: int, stride: int, dilation: int) -> dict[int, list[int]]:
    """Depth taps ``t`` grouped by the residue ``r`` of their input slices ``s i + (t - 1) d`` modulo the stride."""
    found: dict[int, list[int]] = {}
    for t in range(3):
        found.setdefault(((t - 1) * dilation) % stride, []).append(t)
    return {r: taps for r, taps in sorted(found.items()) if r < depth}


class _Builder:
    """Collects the nodes and constants that replace one convolution, named after it."""

    def __init__(self, name: str) -> None:
        self.prefix = name.strip("/").replace("/", "_") + "_slices"
        self.nodes: list[onnx.NodeProto] = []
        self.constants: list[onnx.TensorProto] = []

    def name(self, label: str) -> str:
        return f"{self.prefix}_{label}"

    def constant(self, label: str, values) -> str:
        array = np.asarray(values, dtype=np.int64) if isinstance(values, (list, tuple)) else np.asarray(values)
        self.constants.append(numpy_helper.from_array(array, self.name(label)))
        return self.name(label)

    def node(self, op: str, inputs: list[str], label: str, output: str | None = None, **attributes) -> str:
        out = output or self.name(label)
        self.nodes.append(helper.make_node(op, inputs, [out], name=self.name(label), **attributes))
        return out


def _lower_conv(node: onnx.NodeProto, weight: np.ndarray, bias: np.ndarray | None, shape: list[int]) -> _Builder:
    """The nodes computing ``node`` (a :func:`_lowerable` convolution of input ``shape``) by 2-D convolutions."""
    a = _attributes(node)
    stride, dilation = int(a.get("strides", [1])[0]), int(a.get("dilations", [1])[0])
    c_out, c_in = weight.shape[:2]
    _, _, depth, height, width = shape
    out_depth, out_height, out_width = ((n - 1) // stride + 1 for n in (depth, height, width))
    b = _Builder(node.name or node.output[0])
    slices = b.node("Transpose", [node.input[0]], "to_slices", perm=_TO_SLICES)
    terms = []
    for r, taps in _phases(depth, stride, dilation).items():
        phase = slices
        if stride > 1:
            phase = b.node("Slice", [slices, b.constant(f"phase{r}_start", [r]), b.constant(f"phase{r}_end", [depth]),
                                     b.constant(f"phase{r}_axes", [1]), b.constant(f"phase{r}_steps", [stride])], f"phase{r}")
        rows = len(range(r, depth, stride))
        batch = b.node("Reshape", [phase, b.constant(f"phase{r}_batch_shape", [-1, c_in, height, width])], f"phase{r}_batch")
        inputs = [batch, b.constant(f"phase{r}_weight", np.concatenate([weight[:, :, t] for t in taps], axis=0))]
        if bias is not None and 1 in taps:
            inputs.append(b.constant(f"phase{r}_bias", np.concatenate([bias * (t == 1) for t in taps]).astype(bias.dtype)))
        out = b.node("Conv", inputs, f"phase{r}_taps", kernel_shape=[3, 3], strides=[stride] * 2,
                     dilations=[dilation] * 2, pads=[dilation] * 4)
        out = b.node("Reshape", [out, b.constant(f"phase{r}_split_shape", [-1, rows, len(taps), c_out, out_height, out_width])],
                     f"phase{r}_split")
        for k, t in enumerate(taps):
            shift = ((t - 1) * dilation - r) // stride
            lo, hi = max(0, -shift), min(out_depth, rows - shift)
            if lo >= hi:
                continue
            term = b.node("Slice", [out, b.constant(f"tap{t}_start", [lo + shift, k]), b.constant(f"tap{t}_end", [hi + shift, k + 1]),
                                    b.constant(f"tap{t}_axes", [1, 2])], f"tap{t}")
            if lo > 0 or hi < out_depth:
                term = b.node("Pad", [term, b.constant(f"tap{t}_pad", [0, lo, 0, 0, 0, 0, 0, out_depth - hi, 0, 0, 0, 0])],
                              f"tap{t}_padded")
            terms.append(term)
    total = b.node("Sum", terms, "sum") if len(terms) > 1 else terms[0]
    total = b.node("Reshape", [total, b.constant("out_shape", [-1, out_depth, c_out, out_height, out_width])], "unsplit")
    b.node("Transpose", [total], "to_volume", output=node.output[0], perm=_TO_SLICES)
    return b


def lower(model: onnx.ModelProto) -> onnx.ModelProto:
    """A copy of ``model`` with every lowerable 3x3x3 convolution computed by 2-D convolutions (module notes).

    The inputs' spatial sizes must be fixed (the batch may vary); convolutions of
    other kernels, groups or paddings, and models already lowered, are left as they are.
    The copy's metadata gains ``lowering`` = :data:`LOWERING`.
    """
    model = shape_inference.infer_shapes(model)
    graph = model.graph
    shapes = {v.name: [d.dim_value if d.HasField("dim_value") else -1 for d in v.type.tensor_type.shape.dim]
              for v in [*graph.value_info, *graph.input, *graph.output]}
    constants = _constants(graph)
    nodes: list[onnx.NodeProto] = []
    added: list[onnx.TensorProto] = []
    for node in graph.node:
        if not _lowerable(node, constants, shapes):
            nodes.append(node)
            continue
        bias = constants[node.input[2]] if len(node.input) > 2 and node.input[2] else None
        built = _lower_conv(node, constants[node.input[1]], bias, shapes[node.input[0]])
        nodes.extend(built.nodes)
        added.extend(built.constants)
    used = {name for node in nodes for name in node.input} | {o.name for o in graph.output}
    kept = [i for i in graph.initializer if i.name in used] + added
    nodes = [n for n in nodes if n.op_type != "Constant" or n.output[0] in used]
    del graph.node[:]
    graph.node.extend(nodes)
    del graph.initializer[:]
    graph.initializer.extend(kept)
    del graph.value_info[:]
    props = {p.key: p.value for p in model.metadata_props}
    onnx.helper.set_model_props(model, {**props, "lowering": LOWERING})
    onnx.checker.check_model(model)
    return model
