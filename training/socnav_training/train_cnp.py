"""Train the CNN-CNP on a demonstration folder (``socnav demos``) and export it to ONNX.

    python -m socnav_training.train_cnp --demos ../out/demos/bars --out ../models/cnp --name bars
    python -m socnav_training.train_cnp --demos ../out/demos/eth_ucy --out ../models/cnp --name eth_ucy_forecast
    python -m socnav_training.train_cnp --demos ../out/demos/eth_ucy_plain --out ../models/cnp --name eth_ucy_people --surroundings people

writes ``<out>/<name>.onnx``, ``<name>.parity.json`` (fixed inputs, PyTorch's outputs) and
``<name>.json`` (settings and the report): for the bars task the held-out MSE (coordinates / 30)
and the share of predicted paths clear of the obstacles, plus ``<name>.predictions.svg``; for
eth-ucy the ADE/FDE of the CNP's path against the person's real path and against constant
velocity and against walking straight to the goal. Predictions are conditioned as a planner
conditions them: bars on the path's start (t = 0) and end (t = 1); eth-ucy on the walker's
velocity (as the point t = −1 it would have come from), the start, and the goal (where its
track ends) — nothing of where it is later.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time

import numpy as np
import torch

from . import demos as demo_io
from .cnp_model import SIZES, CnnCnp, gaussian_nll
from .export import add_training_args, write_metadata

CONTRACT = "socnav-cnp/1"


def fixed_context(split: demo_io.Split, idx: np.ndarray, endpoints: bool) -> np.ndarray:
    """The context a planner gives: ``[n, k, 3]`` rows ``(t, x, y)`` — the start at t = 0 and
    either the end at t = 1 (``endpoints``) or, from the position one step before, where the
    walker would have been at t = −1 at its current velocity (the velocity at the scale of the
    path, not of one step)."""
    paths = split.paths[idx]
    n, p = len(idx), paths.shape[1]
    start = np.concatenate((np.zeros((n, 1)), paths[:, 0]), -1)
    if endpoints:
        other = np.concatenate((np.ones((n, 1)), paths[:, -1]), -1)
        return np.stack((start, other), axis=1).astype(np.float32)
    other = np.concatenate((np.full((n, 1), -1.0), (p - 1) * split.previous[idx]), -1)
    return np.stack((other, start), axis=1).astype(np.float32)


def surroundings(split: demo_io.Split, idx: np.ndarray, people: bool) -> torch.Tensor:
    return torch.from_numpy(split.people[idx] if people else split.images[idx])


def batch(split: demo_io.Split, idx: np.ndarray, rng: np.random.Generator, extra: int, queries: int, endpoints: bool, people: bool):
    """Training tensors: the planner's context, and up to ``extra`` random points of the path more."""
    n, p = len(idx), split.paths.shape[1]
    paths = split.paths[idx]
    t = np.linspace(0.0, 1.0, p, dtype=np.float32)
    fixed = fixed_context(split, idx, endpoints)
    extra_i = rng.integers(0, p, size=(n, extra))
    rows = np.arange(n)[:, None]
    extra_pts = np.concatenate((t[extra_i][..., None], paths[rows, extra_i]), axis=-1)
    context = np.concatenate((fixed, extra_pts), axis=1)
    mask = np.ones((n, fixed.shape[1] + extra), dtype=np.float32)
    used = rng.integers(0, extra + 1, size=n)
    mask[:, fixed.shape[1] :] = (np.arange(extra)[None, :] < used[:, None]).astype(np.float32)
    q_i = rng.integers(0, p, size=(n, queries)) if queries < p else np.tile(np.arange(p), (n, 1))
    return (
        torch.from_numpy(context),
        torch.from_numpy(mask),
        torch.from_numpy(split.goals[idx]),
        torch.from_numpy(t[q_i]),
        surroundings(split, idx, people),
        torch.from_numpy(paths[rows, q_i]),
    )


def eval_inputs(split: demo_io.Split, idx: np.ndarray, endpoints: bool, people: bool = False):
    """Inputs as a planner gives them, querying every point."""
    p = split.paths.shape[1]
    t = np.linspace(0.0, 1.0, p, dtype=np.float32)
    context = fixed_context(split, idx, endpoints)
    return (
        torch.from_numpy(context),
        torch.ones(len(idx), context.shape[1]),
        torch.from_numpy(split.goals[idx].copy()),
        torch.from_numpy(np.tile(t, (len(idx), 1))),
        surroundings(split, idx, people),
    )


def predict(model: CnnCnp, split: demo_io.Split, endpoints: bool, chunk: int = 512) -> tuple[np.ndarray, np.ndarray]:
    people = bool(model.people)
    model.eval()
    means, sigmas = [], []
    with torch.no_grad():
        for i in range(0, len(split), chunk):
            m, s = model(*eval_inputs(split, np.arange(i, min(i + chunk, len(split))), endpoints, people))
            means.append(m.numpy())
            sigmas.append(s.numpy())
    return np.concatenate(means), np.concatenate(sigmas)


def bars_report(split: demo_io.Split, mean: np.ndarray, scale: float) -> dict:
    err = (mean - split.paths) / scale
    occupied = split.images[:, 0] > 0.5  # [N, y, x]
    n, side = occupied.shape[0], occupied.shape[1]
    xs = np.clip(np.rint(mean[..., 0]).astype(int), 0, side - 1)
    ys = np.rint(mean[..., 1]).astype(int)
    off = (ys < 0) | (ys >= side)
    ys = np.clip(ys, 0, side - 1)
    rows = np.arange(n)[:, None]
    hit = occupied[rows, ys, xs] | off
    # Padded by 3 cells in y: any bar cell within 3 rows in the same column.
    padded = np.zeros_like(hit)
    for dy in range(-3, 4):
        padded |= occupied[rows, np.clip(ys + dy, 0, side - 1), xs]
    padded |= off
    return {
        "val_mse_scaled": float((err**2).mean()),
        "val_mse_y_scaled": float((err[..., 1] ** 2).mean()),
        "clear_of_obstacles_share": float(1.0 - hit.any(axis=1).mean()),
        "clear_of_padding_share": float(1.0 - padded.any(axis=1).mean()),
    }


def social_report(split: demo_io.Split, mean: np.ndarray) -> dict:
    def ade_fde(pred):
        e = np.linalg.norm(pred[:, 1:] - split.paths[:, 1:], axis=-1)
        return float(e.mean()), float(e[:, -1].mean())

    # The CNP knows the goal; so does walking straight at it at the walker's current speed.
    speed = np.linalg.norm(split.cv_paths[:, 1] - split.cv_paths[:, 0], axis=-1)[:, None]
    dist = np.linalg.norm(split.goals, axis=-1)[:, None]
    k = np.arange(split.paths.shape[1])[None, :]
    reach = np.minimum(speed * k, dist) / np.maximum(dist, 1e-9)
    line = split.paths[:, :1] + split.goals[:, None, :] * reach[..., None]
    cnp, cv, straight = ade_fde(mean), ade_fde(split.cv_paths), ade_fde(line)
    return {
        "test_ade_m": cnp[0],
        "test_fde_m": cnp[1],
        "cv_test_ade_m": cv[0],
        "cv_test_fde_m": cv[1],
        "straight_to_goal_test_ade_m": straight[0],
        "straight_to_goal_test_fde_m": straight[1],
    }


def calibration_scale(split: demo_io.Split, mean: np.ndarray, sigma: np.ndarray) -> float:
    """The factor on σ that puts 68.3 % of the per-axis errors (points after the start) within 1σ."""
    z = np.abs(mean[:, 1:] - split.paths[:, 1:]) / np.maximum(sigma[:, 1:], 1e-6)
    return float(np.quantile(z, 0.6827))


def coverage_report(split: demo_io.Split, mean: np.ndarray, sigma: np.ndarray, scale: float) -> dict:
    """Share of per-axis errors within 1σ and 2σ (68.3 % and 95.4 % when calibrated), raw and
    after multiplying σ by the calibration ``scale``."""
    z = np.abs(mean[:, 1:] - split.paths[:, 1:]) / np.maximum(sigma[:, 1:], 1e-6)
    return {
        "coverage_1sigma_raw": float((z <= 1).mean()),
        "coverage_2sigma_raw": float((z <= 2).mean()),
        "coverage_1sigma": float((z <= scale).mean()),
        "coverage_2sigma": float((z <= 2 * scale).mean()),
    }


def bars_picture(path: str, split: demo_io.Split, mean: np.ndarray, sigma: np.ndarray, count: int = 6) -> None:
    """SVG: bars (grey), demonstration (black), CNP mean (red) and ±2σ in y (light red)."""
    side, cell, cols = split.images.shape[-1], 8, 3
    w = side * cell
    rows = math.ceil(count / cols)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{cols * (w + 10)}" height="{rows * (w + 10) + 24}">',
           '<text x="4" y="16" font-family="sans-serif" font-size="14">bars task, validation: demonstration (black), CNP mean (red), ±2σ (pink)</text>']
    for k in range(min(count, len(split))):
        ox, oy = (k % cols) * (w + 10), (k // cols) * (w + 10) + 24
        X = lambda x: ox + (x + 0.5) * cell  # noqa: E731
        Y = lambda y: oy + w - (y + 0.5) * cell  # noqa: E731
        out.append(f'<rect x="{ox}" y="{oy}" width="{w}" height="{w}" fill="white" stroke="black"/>')
        for yy, xx in zip(*np.nonzero(split.images[k, 0] > 0.5)):
            out.append(f'<rect x="{ox + xx * cell}" y="{oy + w - (yy + 1) * cell}" width="{cell}" height="{cell}" fill="#777"/>')

        def line(pts, colour, width):
            d = " ".join(f"{X(p[0]):.1f},{Y(p[1]):.1f}" for p in pts)
            out.append(f'<polyline points="{d}" fill="none" stroke="{colour}" stroke-width="{width}"/>')

        for sgn in (-2.0, 2.0):
            line(np.stack((mean[k, :, 0], mean[k, :, 1] + sgn * sigma[k, :, 1]), -1), "#f5a0a0", 1)
        line(split.paths[k], "black", 2)
        line(mean[k], "#d02020", 2)
    out.append("</svg>")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(out))


def export(model: CnnCnp, path: str, manifest: dict, extra: dict[str, str]) -> None:
    model.eval()
    c, s = manifest["image"]["channels"], manifest["image"]["side"]
    surround = torch.zeros(2, model.people, 5) if model.people else torch.zeros(2, c, s, s)
    name = "people" if model.people else "image"
    example = (torch.zeros(2, 2, 3), torch.ones(2, 2), torch.zeros(2, 2), torch.zeros(2, 5), surround)
    torch.onnx.export(
        model,
        example,
        path,
        input_names=["context", "context_mask", "goal", "query_t", name],
        output_names=["mean", "sigma"],
        dynamic_axes={
            name: {0: "batch"},
            "context": {0: "batch", 1: "points"},
            "context_mask": {0: "batch", 1: "points"},
            "goal": {0: "batch"},
            "query_t": {0: "batch", 1: "queries"},
            "mean": {0: "batch", 1: "queries"},
            "sigma": {0: "batch", 1: "queries"},
        },
        opset_version=17,
        dynamo=False,
    )
    image = manifest["image"]
    meta = {
        "socnav.contract": CONTRACT,
        "socnav.kind": manifest["kind"],
        "socnav.coordinate_scale": repr(float(manifest["coordinate_scale"])),
        "socnav.image_side": str(image["side"]),
        "socnav.image_channels": str(image["channels"]),
        **({"socnav.image_resolution_m": repr(image["resolution_m"]), "socnav.image_behind_m": repr(image["behind_m"])} if "resolution_m" in image else {}),
        "socnav.conditioning": manifest.get("conditioning", "endpoints"),
        **({"socnav.horizon_s": repr(manifest["horizon_s"])} if "horizon_s" in manifest else {}),
        **({"socnav.forecasts": str(manifest["spec"]["forecasts"]).lower()} if "forecasts" in manifest.get("spec", {}) else {}),
        **extra,
    }
    write_metadata(path, meta)


def write_parity(model: CnnCnp, split: demo_io.Split, path: str, split_endpoints: bool, count: int = 6) -> None:
    model.eval()
    inputs = eval_inputs(split, np.arange(min(count, len(split))), split_endpoints, bool(model.people))
    with torch.no_grad():
        mean, sigma = model(*inputs)
    names = ["context", "context_mask", "goal", "query_t", "people" if model.people else "image"]
    doc = {n: {"shape": list(v.shape), "data": v.numpy().ravel().tolist()} for n, v in zip(names, inputs)}
    doc["mean"] = {"shape": list(mean.shape), "data": mean.numpy().ravel().tolist()}
    doc["sigma"] = {"shape": list(sigma.shape), "data": sigma.numpy().ravel().tolist()}
    with open(path, "w", encoding="utf-8") as f:
        json.dump(doc, f)


def train(args: argparse.Namespace) -> dict:
    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    rng = np.random.default_rng(args.seed)
    data, sources = demo_io.load_many(args.demos)
    train_split, val_split = data.splits["train"], data.splits["val"]
    test_split = data.splits.get("test", val_split)
    endpoints = data.conditioning == "endpoints"
    people = data.manifest.get("nearest_people", 0) if args.surroundings == "people" else 0
    if args.surroundings == "people" and not people:
        raise ValueError(f"{args.demos}: no people vectors in these demonstrations (eth-ucy demos have them)")
    model = CnnCnp(data.manifest["image"]["channels"], data.manifest["image"]["side"], data.coordinate_scale, args.size, people)
    optimizer = torch.optim.Adam(model.parameters(), lr=args.lr)
    steps_per_epoch = math.ceil(len(train_split) / args.batch)
    started, step, history = time.monotonic(), 0, []
    best, best_state = float("inf"), None
    val_idx = np.arange(min(len(val_split), 2000))
    for epoch in range(1, args.epochs + 1):
        model.train()
        order = rng.permutation(len(train_split))
        total = 0.0
        for i in range(steps_per_epoch):
            if args.max_steps and step >= args.max_steps:
                break
            idx = order[i * args.batch : (i + 1) * args.batch]
            *inputs, truth = batch(train_split, idx, rng, args.extra_context, args.queries, endpoints, bool(people))
            mean, sigma = model(*inputs)
            loss = gaussian_nll(mean, sigma, truth)
            optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 5.0)
            optimizer.step()
            total += float(loss.detach())
            step += 1
        model.eval()
        with torch.no_grad():
            m, s = model(*eval_inputs(val_split, val_idx, endpoints, bool(people)))
            truth = torch.from_numpy(val_split.paths[val_idx])
            val_nll = float(gaussian_nll(m, s, truth))
            val_mse = float((((m - truth) / data.coordinate_scale) ** 2).mean())
        history.append({"epoch": epoch, "train_nll": total / max(1, steps_per_epoch), "val_nll": val_nll, "val_mse_scaled": val_mse})
        print(f"[{args.name}] epoch {epoch:3d}  train NLL {total / max(1, steps_per_epoch):.4f}  val NLL {val_nll:.4f}  val MSE/scale² {val_mse:.5f}", flush=True)
        if val_nll < best:
            best, best_state = val_nll, {k: v.clone() for k, v in model.state_dict().items()}
        if (args.max_steps and step >= args.max_steps) or time.monotonic() - started > args.max_minutes * 60:
            break
    if best_state is not None:
        model.load_state_dict(best_state)
    os.makedirs(args.out, exist_ok=True)
    mean, sigma = predict(model, test_split, endpoints)
    sigma_scale, by_source = 1.0, {}
    if data.kind == "synthetic-bars":
        report = bars_report(test_split, mean, data.coordinate_scale)
        bars_picture(os.path.join(args.out, f"{args.name}.predictions.svg"), test_split, mean, sigma)
    else:
        # σ calibrated on validation (never on test): the factor that puts 68.3 % of the
        # per-axis errors within 1σ; the planner multiplies the model's σ by it.
        val_mean, val_sigma = predict(model, val_split, endpoints)
        sigma_scale = calibration_scale(val_split, val_mean, val_sigma)
        report = {**social_report(test_split, mean), **coverage_report(test_split, mean, sigma, sigma_scale)}
        for folder, demos in zip(args.demos, sources):
            if "test" in demos.splits:
                m, s_ = predict(model, demos.splits["test"], endpoints)
                by_source[folder] = {**social_report(demos.splits["test"], m), **coverage_report(demos.splits["test"], m, s_, sigma_scale)}
    onnx_path = os.path.join(args.out, f"{args.name}.onnx")
    export(model, onnx_path, data.manifest, {"socnav.name": args.name, "socnav.size": args.size, "socnav.surroundings": args.surroundings, "socnav.sigma_scale": f"{sigma_scale:.6g}"})
    write_parity(model, test_split, os.path.join(args.out, f"{args.name}.parity.json"), endpoints)
    result = {
        "name": args.name,
        "kind": data.kind,
        "demos": data.manifest.get("spec"),
        "size": args.size,
        "surroundings": args.surroundings,
        "architecture": SIZES[args.size],
        "seed": args.seed,
        "epochs_run": len(history),
        "batch": args.batch,
        "lr": args.lr,
        "train_demos": len(train_split),
        "eval_split": "test" if "test" in data.splits else "val",
        "eval_demos": len(test_split),
        "train_minutes": round((time.monotonic() - started) / 60, 2),
        "sigma_scale": sigma_scale,
        **report,
        "test_by_demos": by_source,
        "history": history,
    }
    with open(os.path.join(args.out, f"{args.name}.json"), "w", encoding="utf-8") as f:
        json.dump(result, f, indent=1)
    print(f"[{args.name}] " + ", ".join(f"{k} {v:.4f}" for k, v in report.items()) + f" -> {onnx_path}", flush=True)
    return result


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--demos", required=True, nargs="+", help="folder(s) written by `socnav demos`; several are mixed (train and val concatenated, the first's test reported)")
    p.add_argument("--out", default="models/cnp")
    p.add_argument("--name", required=True, help="model file stem")
    p.add_argument("--size", choices=sorted(SIZES), default="cpu", help="cpu (default) or the paper's sizes")
    p.add_argument("--surroundings", choices=["image", "people"], default="image", help="the CNN on the image, or an MLP on the nearest people (vector variant)")
    add_training_args(p, epochs=20, batch=128)
    p.add_argument("--extra-context", type=int, default=3, help="random context points beside the endpoints")
    p.add_argument("--queries", type=int, default=24, help="query points per demonstration")
    return p


def main() -> None:
    train(parser().parse_args())


if __name__ == "__main__":
    main()
