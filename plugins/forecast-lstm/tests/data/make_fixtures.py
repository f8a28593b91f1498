"""Writes the malformed models the plugin's error tests load (run with the project's venv:
``.venv/bin/python plugins/forecast-lstm/tests/data/make_fixtures.py``)."""

import os

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

HERE = os.path.dirname(os.path.abspath(__file__))


def save(graph: onnx.GraphProto, name: str) -> None:
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    onnx.checker.check_model(model)
    onnx.save(model, os.path.join(HERE, name))


def tensor(name: str, dims: list) -> onnx.ValueInfoProto:
    return helper.make_tensor_value_info(name, TensorProto.FLOAT, dims)


def twelve_from_eight(inp: str, scale: float) -> tuple[list, list]:
    """Nodes turning [N, 8, 2] into pred_xy [N, 12, 2] (scaled) and pred_sigma [N, 12]."""
    nodes = [
        helper.make_node("Slice", [inp, "s0", "s4", "ax1"], ["head"]),
        helper.make_node("Concat", [inp, "head"], ["twelve"], axis=1),
        helper.make_node("Mul", ["twelve", "scale"], ["pred_xy"]),
        helper.make_node("ReduceSum", ["pred_xy", "ax2"], ["pred_sigma"], keepdims=0),
    ]
    inits = [
        numpy_helper.from_array(np.array([0], dtype=np.int64), "s0"),
        numpy_helper.from_array(np.array([4], dtype=np.int64), "s4"),
        numpy_helper.from_array(np.array([1], dtype=np.int64), "ax1"),
        numpy_helper.from_array(np.array([2], dtype=np.int64), "ax2"),
        numpy_helper.from_array(np.array(scale, dtype=np.float32), "scale"),
    ]
    return nodes, inits


outputs = [tensor("pred_xy", ["agents", 12, 2]), tensor("pred_sigma", ["agents", 12])]

nodes, inits = twelve_from_eight("positions", 1.0)
save(helper.make_graph(nodes, "wrong_input_name", [tensor("positions", ["agents", 8, 2])], outputs, inits), "wrong_input_name.onnx")

nodes, inits = twelve_from_eight("obs_xy", 1.0)
save(helper.make_graph(nodes, "wrong_shape", [tensor("obs_xy", ["agents", 8, 3])], [tensor("pred_xy", ["agents", 12, 3]), tensor("pred_sigma", ["agents", 12])], inits), "wrong_shape.onnx")

nodes, inits = twelve_from_eight("obs_xy", float("inf"))
save(helper.make_graph(nodes, "non_finite", [tensor("obs_xy", ["agents", 8, 2])], outputs, inits), "non_finite.onnx")
