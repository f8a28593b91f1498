"""ONNX export of a trained forecaster, with its contract in the model's metadata and a parity
fixture (fixed inputs and PyTorch's outputs) that the Rust tests replay through ort."""

from __future__ import annotations

import json

import numpy as np
import onnx
import torch

CONTRACT = "socnav-forecast/1"


def export_onnx(model: torch.nn.Module, path: str, obs_len: int, dt_s: float, extra: dict[str, str]) -> None:
    model.eval()
    example = torch.zeros(3, obs_len, 2)
    example[:, :, 0] = torch.arange(obs_len, dtype=torch.float32) * 0.4
    torch.onnx.export(
        model,
        (example,),
        path,
        input_names=["obs_xy"],
        output_names=["pred_xy", "pred_sigma"],
        dynamic_axes={"obs_xy": {0: "agents"}, "pred_xy": {0: "agents"}, "pred_sigma": {0: "agents"}},
        opset_version=17,
        dynamo=False,
    )
    write_metadata(path, {"socnav.contract": CONTRACT, "socnav.dt_s": repr(dt_s), **extra})


def write_metadata(path: str, meta: dict[str, str]) -> None:
    """Adds ``meta`` to the exported model's metadata, checks the model and saves it."""
    m = onnx.load(path)
    for key, value in meta.items():
        prop = m.metadata_props.add()
        prop.key, prop.value = key, value
    onnx.checker.check_model(m)
    onnx.save(m, path)


def add_training_args(p, epochs: int, batch: int, batch_help: str | None = None) -> None:
    """The arguments every trainer takes: epochs, time and step limits, batch, lr, seed, threads."""
    p.add_argument("--epochs", type=int, default=epochs)
    p.add_argument("--max-minutes", type=float, default=12.0)
    p.add_argument("--max-steps", type=int, default=0, help="stop after this many optimiser steps (0: no limit)")
    p.add_argument("--batch", type=int, default=batch, help=batch_help)
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=2)


def parity_inputs(obs_pool: np.ndarray, count: int = 24, seed: int = 7) -> np.ndarray:
    """Fixed inputs: real tracks, a standing person and a reversing one."""
    rng = np.random.default_rng(seed)
    picked = obs_pool[rng.choice(len(obs_pool), size=min(count, len(obs_pool)), replace=False)]
    standing = np.repeat(picked[:1, -1:, :], picked.shape[1], axis=1)
    reversing = picked[1:2, ::-1, :].copy()
    return np.concatenate([picked, standing, reversing]).astype(np.float32)


def write_parity(model: torch.nn.Module, obs: np.ndarray, path: str) -> None:
    model.eval()
    with torch.no_grad():
        pred, sigma = model(torch.from_numpy(obs))
    doc = {
        "obs_xy": {"shape": list(obs.shape), "data": obs.ravel().tolist()},
        "pred_xy": {"shape": list(pred.shape), "data": pred.numpy().ravel().tolist()},
        "pred_sigma": {"shape": list(sigma.shape), "data": sigma.numpy().ravel().tolist()},
    }
    with open(path, "w", encoding="utf-8") as f:
        json.dump(doc, f)
