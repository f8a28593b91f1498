"""Train the LSTM forecaster on one leave-one-scene-out fold of ETH/UCY and export it.

    python -m socnav_training.train_lstm --data ../shared/data/eth_ucy --scene eth --out models/lstm

writes ``<out>/<scene>.onnx``, ``<out>/<scene>.parity.json`` (fixed inputs and PyTorch's outputs)
and ``<out>/<scene>.json`` (settings and measured ADE/FDE). Training stops after ``--epochs`` or
``--max-minutes``, whichever comes first; the epoch with the best validation ADE is exported.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time

import numpy as np
import torch

from . import eth_ucy
from .export import add_training_args, export_onnx, parity_inputs, write_parity
from .lstm_model import LstmForecaster, gaussian_nll


def augment(traj: torch.Tensor, generator: torch.Generator, scale_range: tuple[float, float]) -> torch.Tensor:
    """Random rotation, mirroring and scaling (walking speed) of whole scenes ``[B, N, T, 2]``."""
    b = traj.shape[0]
    low, high = scale_range
    scale = (low + (high - low) * torch.rand(b, generator=generator))[:, None, None]
    theta = torch.rand(b, generator=generator) * (2 * math.pi)
    c, s = torch.cos(theta)[:, None, None], torch.sin(theta)[:, None, None]
    mirror = torch.where(torch.rand(b, generator=generator) < 0.5, -1.0, 1.0)[:, None, None]
    x, y = traj[..., 0] * scale, traj[..., 1] * scale * mirror
    return torch.stack((c * x - s * y, s * x + c * y), dim=-1)


def scene_batches(windows: eth_ucy.Windows, max_agents: int) -> list[tuple[torch.Tensor, torch.Tensor]]:
    """Scenes grouped by size into padded batches of at most ``max_agents`` slots:
    ``traj [B, N, T, 2]`` and ``mask [B, N]``."""
    starts = windows.seq_start
    sizes = starts[1:] - starts[:-1]
    order = np.argsort(sizes, kind="stable")
    batches, current = [], []
    for scene in order:
        width = max([sizes[i] for i in current] + [sizes[scene]])
        if current and width * (len(current) + 1) > max_agents:
            batches.append(current)
            current = []
        current.append(scene)
    if current:
        batches.append(current)
    out = []
    for group in batches:
        width = max(sizes[i] for i in group)
        traj = np.zeros((len(group), width, windows.traj.shape[1], 2), dtype=np.float32)
        mask = np.zeros((len(group), width), dtype=np.float32)
        for row, scene in enumerate(group):
            n = sizes[scene]
            traj[row, :n] = windows.traj[starts[scene] : starts[scene] + n]
            # Padding repeats the scene's first agent far away, so no NaN reaches the pooling.
            traj[row, n:] = traj[row, :1] + 1e3
            mask[row, :n] = 1.0
        out.append((torch.from_numpy(traj), torch.from_numpy(mask)))
    return out


def evaluate(model: LstmForecaster, batches: list[tuple[torch.Tensor, torch.Tensor]]) -> tuple[float, float]:
    model.eval()
    ade_sum, fde_sum, count = 0.0, 0.0, 0.0
    with torch.no_grad():
        for traj, mask in batches:
            pred, _ = model.forward_scenes(traj[:, :, : eth_ucy.OBS_LEN], mask)
            err = torch.linalg.vector_norm(pred - traj[:, :, eth_ucy.OBS_LEN :], dim=-1)
            ade_sum += float((err.mean(-1) * mask).sum())
            fde_sum += float((err[..., -1] * mask).sum())
            count += float(mask.sum())
    return ade_sum / count, fde_sum / count


def train(args: argparse.Namespace) -> dict:
    torch.manual_seed(args.seed)
    np.random.seed(args.seed)
    torch.set_num_threads(args.threads)
    generator = torch.Generator().manual_seed(args.seed)
    train_w = eth_ucy.load_split(args.data, args.scene, "train")
    val_w = eth_ucy.load_split(args.data, args.scene, "val")
    test_w = eth_ucy.load_split(args.data, args.scene, "test")
    model = LstmForecaster(hidden=args.hidden, embed=args.embed, social=args.social)
    optimizer = torch.optim.Adam(model.parameters(), lr=args.lr)
    train_batches = scene_batches(train_w, args.batch)
    val_batches = scene_batches(val_w, 4096)
    total_steps = max(1, args.epochs * len(train_batches))
    scheduler = torch.optim.lr_scheduler.OneCycleLR(optimizer, max_lr=args.lr, total_steps=total_steps)
    best = (float("inf"), float("inf"))
    best_state = {k: v.clone() for k, v in model.state_dict().items()}
    best_epoch, epochs_run, step = 0, 0, 0
    started = time.monotonic()
    history = []
    for epoch in range(1, args.epochs + 1):
        model.train()
        order = torch.randperm(len(train_batches), generator=generator)
        total, seen = 0.0, 0.0
        for index in order.tolist():
            if args.max_steps and step >= args.max_steps:
                break
            traj, mask = train_batches[index]
            traj = augment(traj, generator, (args.scale_min, args.scale_max))
            obs, truth = traj[:, :, : eth_ucy.OBS_LEN], traj[:, :, eth_ucy.OBS_LEN :]
            pred, sigma = model.forward_scenes(obs, mask)
            valid = mask.bool()
            pred, sigma, truth = pred[valid], sigma[valid], truth[valid]
            ade = torch.linalg.vector_norm(pred - truth, dim=-1).mean()
            # The mean learns from the displacement error (the metric); σ from the NLL of the
            # detached mean, so a confident σ cannot pull the mean towards the average path.
            loss = args.ade_weight * ade + gaussian_nll(pred.detach(), sigma, truth)
            optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
            optimizer.step()
            if step + 1 < total_steps:
                scheduler.step()
            step += 1
            total += float(loss.detach()) * len(pred)
            seen += len(pred)
        epochs_run = epoch
        val = evaluate(model, val_batches)
        history.append({"epoch": epoch, "train_loss": total / max(seen, 1), "val_ade_m": val[0], "val_fde_m": val[1]})
        print(f"[{args.scene}] epoch {epoch:3d}  loss {total / max(seen, 1):.4f}  val ADE {val[0]:.3f} FDE {val[1]:.3f}", flush=True)
        if val[0] < best[0]:
            best, best_epoch = val, epoch
            best_state = {k: v.clone() for k, v in model.state_dict().items()}
        if (args.max_steps and step >= args.max_steps) or time.monotonic() - started > args.max_minutes * 60:
            break
    model.load_state_dict(best_state)
    test = evaluate(model, scene_batches(test_w, 4096))
    cv_test = eth_ucy.ade_fde(eth_ucy.constant_velocity(test_w.obs), test_w.pred)
    os.makedirs(args.out, exist_ok=True)
    model_name = "social-lstm-encoder-decoder" if args.social else "lstm-encoder-decoder"
    onnx_path = os.path.join(args.out, f"{args.scene}.onnx")
    export_onnx(
        model,
        onnx_path,
        eth_ucy.OBS_LEN,
        eth_ucy.DT_S,
        {"socnav.model": model_name, "socnav.test_scene": args.scene, "socnav.rows": "one scene"},
    )
    write_parity(model, parity_inputs(test_w.obs), os.path.join(args.out, f"{args.scene}.parity.json"))
    report = {
        "scene": args.scene,
        "model": model_name,
        "social": args.social,
        "hidden": args.hidden,
        "embed": args.embed,
        "seed": args.seed,
        "epochs_run": epochs_run,
        "best_epoch": best_epoch,
        "batch": args.batch,
        "lr": args.lr,
        "ade_weight": args.ade_weight,
        "scale_range": [args.scale_min, args.scale_max],
        "train_windows": len(train_w),
        "val_windows": len(val_w),
        "test_windows": len(test_w),
        "train_minutes": round((time.monotonic() - started) / 60, 2),
        "val_ade_m": best[0],
        "val_fde_m": best[1],
        "test_ade_m": test[0],
        "test_fde_m": test[1],
        "cv_test_ade_m": cv_test[0],
        "cv_test_fde_m": cv_test[1],
        "history": history,
    }
    with open(os.path.join(args.out, f"{args.scene}.json"), "w", encoding="utf-8") as f:
        json.dump(report, f, indent=1)
    print(
        f"[{args.scene}] best epoch {best_epoch}: test ADE/FDE {test[0]:.3f}/{test[1]:.3f} "
        f"(constant velocity {cv_test[0]:.3f}/{cv_test[1]:.3f}) -> {onnx_path}",
        flush=True,
    )
    return report


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", required=True, help="ETH/UCY root with <scene>/{train,val,test}/*.txt")
    p.add_argument("--scene", required=True, choices=eth_ucy.SCENES, help="held-out test scene")
    p.add_argument("--out", default="models/lstm", help="output folder")
    add_training_args(p, epochs=10, batch=256, batch_help="agent slots per batch (scenes are padded)")
    p.add_argument("--social", action=argparse.BooleanOptionalAction, default=False, help="pool neighbours (no gain measured)")
    p.add_argument("--hidden", type=int, default=64)
    p.add_argument("--embed", type=int, default=32)
    p.add_argument("--ade-weight", type=float, default=1.0, help="weight of the ADE term (the mean's loss) beside the NLL (σ's loss)")
    p.add_argument("--scale-min", type=float, default=0.7, help="smallest random scale of a window")
    p.add_argument("--scale-max", type=float, default=1.5, help="largest random scale of a window")
    return p


def main() -> None:
    train(parser().parse_args())


if __name__ == "__main__":
    main()
