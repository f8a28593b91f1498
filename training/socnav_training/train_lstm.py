"""Train the LSTM forecaster on one leave-one-scene-out fold of ETH/UCY and export it.

    python -m socnav_training.train_lstm --data ../shared/data/eth_ucy --scene eth --out models/lstm

writes ``<out>/<scene>.onnx``, ``<out>/<scene>.parity.json`` (fixed inputs and PyTorch's outputs)
and ``<out>/<scene>.json`` (settings, learning curve, measured ADE/FDE and coverage). Training
stops when validation ADE has not improved for ``--patience`` epochs, or at ``--epochs`` or
``--max-minutes``; the epoch with the best validation ADE is exported, its σ scaled so that 39.3 %
of validation points fall within 1σ. ``--scene all`` trains the deployment model on every scene.
``--checkpoint FILE`` makes a run resumable (saved after every epoch).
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
from .lstm_model import ANCHORS, DECODERS, SOCIAL_MODES, LstmForecaster, gaussian_nll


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


def track_noise(shape: torch.Size, max_m: float, share: float, generator: torch.Generator) -> torch.Tensor:
    """Annotation noise for observed positions ``[B, N, T, 2]``: white, on a random ``share`` of
    the tracks, with a standard deviation drawn for each of them uniformly in ``[0, max_m]``, so
    that a track's own jitter tells the model how much to smooth it (the biwi recordings jitter,
    the UCY ones barely)."""
    level = max_m * torch.rand(shape[:2] + (1, 1), generator=generator)
    noisy = (torch.rand(shape[:2] + (1, 1), generator=generator) < share).to(level.dtype)
    return level * noisy * torch.randn(shape, generator=generator)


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


def errors_and_sigmas(model: LstmForecaster, batches) -> tuple[np.ndarray, np.ndarray]:
    """Every real agent's displacement errors ``[N, 12]`` and σ ``[N, 12]`` on ``batches``."""
    model.eval()
    errs, sigmas = [], []
    with torch.no_grad():
        for traj, mask in batches:
            pred, sigma = model.forward_scenes(traj[:, :, : eth_ucy.OBS_LEN], mask)
            err = torch.linalg.vector_norm(pred - traj[:, :, eth_ucy.OBS_LEN :], dim=-1)
            valid = mask.bool()
            errs.append(err[valid].numpy())
            sigmas.append(sigma[valid].numpy())
    return np.concatenate(errs), np.concatenate(sigmas)


CALIBRATED_1SIGMA = 1.0 - math.exp(-0.5)  # share within 1σ of an isotropic 2-D Gaussian
CALIBRATED_2SIGMA = 1.0 - math.exp(-2.0)


def coverage(err: np.ndarray, sigma: np.ndarray) -> dict:
    return {"coverage_1sigma": float((err <= sigma).mean()), "coverage_2sigma": float((err <= 2 * sigma).mean())}


def split_windows(args: argparse.Namespace, split: str) -> eth_ucy.Windows:
    """The fold's ``split``; for ``--scene all`` (the deployment model) every recording's
    ``train`` or ``val`` part once (each fold's folders hold the other scenes' parts), and no test."""
    if args.scene == "all":
        return eth_ucy.load_files(eth_ucy.all_recording_parts(args.data, split))
    if not args.inner_test:
        return eth_ucy.load_split(args.data, args.scene, split)
    return eth_ucy.load_files([f for f in fold_files(args, split) if not inner_test_file(args, f)])


def fold_files(args: argparse.Namespace, split: str) -> list[str]:
    return eth_ucy.txt_files(os.path.join(args.data, args.scene, split))


def inner_test_file(args: argparse.Namespace, path: str) -> bool:
    return os.path.basename(path).startswith(args.inner_test)


def inner_test_windows(args: argparse.Namespace) -> eth_ucy.Windows:
    """Nested validation: the train and val parts of the recording ``--inner-test`` names, which
    ``split_windows`` then leaves out of training and validation; the fold's test scene is not read."""
    files = [f for split in ("train", "val") for f in fold_files(args, split) if inner_test_file(args, f)]
    if not files:
        raise SystemExit(f"--inner-test {args.inner_test}: no such recording in the {args.scene} fold's train/val folders")
    return eth_ucy.load_files(files)


def train(args: argparse.Namespace) -> dict:
    torch.manual_seed(args.seed)
    np.random.seed(args.seed)
    torch.set_num_threads(args.threads)
    generator = torch.Generator().manual_seed(args.seed)
    train_w = split_windows(args, "train")
    val_w = split_windows(args, "val")
    if args.inner_test:
        test_w = inner_test_windows(args)
    else:
        test_w = None if args.scene == "all" else eth_ucy.load_split(args.data, args.scene, "test")
    model = LstmForecaster(hidden=args.hidden, embed=args.embed, social=args.social, decoder=args.decoder, anchor=args.anchor)
    optimizer = torch.optim.Adam(model.parameters(), lr=args.lr)
    train_batches = scene_batches(train_w, args.batch)
    # plateau: the rate halves when validation stops improving; onecycle: warm-up then
    # annealing over --epochs. Either way training stops after --patience epochs without a
    # better validation ADE (or at --epochs, --max-minutes, --max-steps).
    if args.schedule == "plateau":
        scheduler = torch.optim.lr_scheduler.ReduceLROnPlateau(optimizer, factor=0.5, patience=args.patience // 3)
    else:
        scheduler = torch.optim.lr_scheduler.OneCycleLR(
            optimizer, max_lr=args.lr, total_steps=max(1, args.epochs * len(train_batches))
        )
    val_batches = scene_batches(val_w, 4096)
    best = (float("inf"), float("inf"))
    best_state = {k: v.clone() for k, v in model.state_dict().items()}
    best_epoch, epochs_run, step, start_epoch = 0, 0, 0, 1
    history = []
    minutes_before = 0.0
    if args.checkpoint and os.path.exists(args.checkpoint):
        saved = torch.load(args.checkpoint, weights_only=False)
        if saved["settings"] != settings_of(args):
            raise SystemExit(f"{args.checkpoint}: written with other settings ({saved['settings']}); delete it to start again")
        model.load_state_dict(saved["model"])
        optimizer.load_state_dict(saved["optimizer"])
        scheduler.load_state_dict(saved["scheduler"])
        generator.set_state(saved["generator"])
        best, best_state, best_epoch = tuple(saved["best"]), saved["best_state"], saved["best_epoch"]
        history, step, epochs_run = saved["history"], saved["step"], saved["epoch"]
        start_epoch, minutes_before = saved["epoch"] + 1, saved["minutes"]
        print(f"[{args.scene}] resuming after epoch {saved['epoch']} from {args.checkpoint}", flush=True)
    started = time.monotonic()
    minutes = lambda: minutes_before + (time.monotonic() - started) / 60  # noqa: E731
    stopped = "epochs"
    for epoch in range(start_epoch, args.epochs + 1):
        if epoch - best_epoch > args.patience and best_epoch > 0:
            stopped = "patience"
            break
        if minutes() > args.max_minutes:
            stopped = "minutes"
            break
        if args.max_steps and step >= args.max_steps:
            stopped = "steps"
            break
        model.train()
        order = torch.randperm(len(train_batches), generator=generator)
        total, seen = 0.0, 0.0
        for index in order.tolist():
            if args.max_steps and step >= args.max_steps:
                break
            traj, mask = train_batches[index]
            traj = augment(traj, generator, (args.scale_min, args.scale_max))
            obs, truth = traj[:, :, : eth_ucy.OBS_LEN], traj[:, :, eth_ucy.OBS_LEN :]
            if args.obs_noise_m > 0:
                obs = obs + args.obs_noise_m * torch.randn(obs.shape, generator=generator)
            if args.track_noise_max_m > 0:
                obs = obs + track_noise(obs.shape, args.track_noise_max_m, args.track_noise_share, generator)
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
            if args.schedule == "onecycle" and step + 1 < args.epochs * len(train_batches):
                scheduler.step()
            step += 1
            total += float(loss.detach()) * len(pred)
            seen += len(pred)
        epochs_run = epoch
        val = evaluate(model, val_batches)
        if args.schedule == "plateau":
            scheduler.step(val[0])
        lr = optimizer.param_groups[0]["lr"]
        history.append({"epoch": epoch, "train_loss": total / max(seen, 1), "val_ade_m": val[0], "val_fde_m": val[1], "lr": lr})
        if val[0] < best[0]:
            best, best_epoch = val, epoch
            best_state = {k: v.clone() for k, v in model.state_dict().items()}
        print(
            f"[{args.scene}] epoch {epoch:3d}/{args.epochs}  {minutes():5.1f} min  loss {total / max(seen, 1):.4f}  "
            f"val ADE {val[0]:.4f} FDE {val[1]:.4f}  best {best[0]:.4f} (epoch {best_epoch})  lr {lr:.1e}",
            flush=True,
        )
        if args.checkpoint:
            os.makedirs(os.path.dirname(os.path.abspath(args.checkpoint)), exist_ok=True)
            torch.save(
                {
                    "settings": settings_of(args), "model": model.state_dict(), "optimizer": optimizer.state_dict(),
                    "scheduler": scheduler.state_dict(), "generator": generator.get_state(), "best": list(best),
                    "best_state": best_state, "best_epoch": best_epoch, "history": history, "step": step,
                    "epoch": epoch, "minutes": minutes(),
                },
                args.checkpoint + ".tmp",
            )
            os.replace(args.checkpoint + ".tmp", args.checkpoint)
    model.load_state_dict(best_state)
    # Calibration on validation: σ scaled so that the share of validation points within 1σ is
    # a 2-D Gaussian's 39.3 % (the NLL alone leaves σ too wide where errors are heavy-tailed).
    val_err, val_sigma = errors_and_sigmas(model, val_batches)
    raw_val_coverage = coverage(val_err, val_sigma)
    scale = float(np.quantile(val_err / val_sigma, CALIBRATED_1SIGMA))
    model.sigma_scale.fill_(scale)
    val_coverage = coverage(val_err, val_sigma * scale)
    test, test_coverage, cv_test = None, None, None
    if test_w is not None:
        test_batches = scene_batches(test_w, 4096)
        test = evaluate(model, test_batches)
        test_coverage = coverage(*errors_and_sigmas(model, test_batches))
        cv_test = eth_ucy.ade_fde(eth_ucy.constant_velocity(test_w.obs), test_w.pred)
    os.makedirs(args.out, exist_ok=True)
    social_name = {"none": "", "max-pool": "social-", "attention": "attention-"}[args.social]
    model_name = f"{social_name}lstm-encoder-{args.decoder}-decoder"
    onnx_path = os.path.join(args.out, f"{args.scene}.onnx")
    export_onnx(
        model,
        onnx_path,
        eth_ucy.OBS_LEN,
        eth_ucy.DT_S,
        {"socnav.model": model_name, "socnav.test_scene": args.scene if test_w is not None else "none", "socnav.rows": "one scene"},
    )
    write_parity(model, parity_inputs((test_w or val_w).obs), os.path.join(args.out, f"{args.scene}.parity.json"))
    report = {
        "scene": args.scene,
        "model": model_name,
        "social": args.social,
        **settings_of(args),
        "epochs_run": epochs_run,
        "best_epoch": best_epoch,
        "stopped_by": stopped,
        "optimizer_steps": step,
        "train_windows": len(train_w),
        "val_windows": len(val_w),
        "test_windows": len(test_w) if test_w is not None else 0,
        "train_minutes": round(minutes(), 2),
        "val_ade_m": best[0],
        "val_fde_m": best[1],
        "sigma_scale": scale,
        "val_coverage_uncalibrated": raw_val_coverage,
        "val_coverage": val_coverage,
        "history": history,
    }
    if test is not None:
        report.update(
            {"test_ade_m": test[0], "test_fde_m": test[1], "test_coverage": test_coverage, "cv_test_ade_m": cv_test[0], "cv_test_fde_m": cv_test[1]}
        )
    with open(os.path.join(args.out, f"{args.scene}.json"), "w", encoding="utf-8") as f:
        json.dump(report, f, indent=1)
    summary = f"test ADE/FDE {test[0]:.3f}/{test[1]:.3f} (constant velocity {cv_test[0]:.3f}/{cv_test[1]:.3f})" if test else f"val ADE/FDE {best[0]:.3f}/{best[1]:.3f}"
    print(f"[{args.scene}] best epoch {best_epoch} of {epochs_run} ({stopped}): {summary}, σ × {scale:.3f} -> {onnx_path}", flush=True)
    return report


def settings_of(args: argparse.Namespace) -> dict:
    """What a checkpoint must agree with to be resumed."""
    keys = ("social", "decoder", "anchor", "schedule", "hidden", "embed", "seed", "batch", "lr", "ade_weight", "scale_min", "scale_max", "obs_noise_m", "track_noise_max_m", "track_noise_share", "inner_test", "patience")
    return {k: getattr(args, k) for k in keys}


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", required=True, help="ETH/UCY root with <scene>/{train,val,test}/*.txt")
    p.add_argument(
        "--scene",
        required=True,
        choices=(*eth_ucy.SCENES, "all"),
        help="held-out test scene, or all: the deployment model (every scene's train part; val for early stopping and σ)",
    )
    p.add_argument("--out", default="models/lstm", help="output folder")
    add_training_args(p, epochs=300, batch=256, batch_help="agent slots per batch (scenes are padded)")
    p.add_argument(
        "--schedule",
        choices=("plateau", "onecycle"),
        default="plateau",
        help="learning rate: halved on a validation plateau, or one cycle over --epochs",
    )
    p.add_argument("--patience", type=int, default=12, help="stop after this many epochs without a better validation ADE")
    p.add_argument("--checkpoint", default="", help="resume from / save every epoch to this file (e.g. out/lstm/eth.pt)")
    p.add_argument("--social", choices=SOCIAL_MODES, default="attention", help="how neighbours are read (none: the ablation)")
    p.add_argument(
        "--decoder",
        choices=DECODERS,
        default="lstm",
        help="step by step (lstm) or all 12 steps at once (mlp: cheaper to run, measured worse on validation)",
    )
    p.add_argument(
        "--anchor",
        choices=ANCHORS,
        default="last",
        help="what the corrections are added to: constant velocity from the last displacement, or a learned blend of the last 1…7 steps' mean displacements",
    )
    p.add_argument(
        "--obs-noise-m",
        type=float,
        default=0.0,
        help="Gaussian noise added to observed positions while training, m (0.01 measured worse on the univ fold: it blurs the last displacement the predictions are anchored to)",
    )
    p.add_argument(
        "--track-noise-max-m",
        type=float,
        default=0.0,
        help="white noise added to each track's observed positions while training, its σ drawn per track in [0, this], m",
    )
    p.add_argument("--track-noise-share", type=float, default=1.0, help="share of the tracks that get --track-noise-max-m's noise")
    p.add_argument(
        "--inner-test",
        default="",
        help="nested validation: leave this recording (a file-name prefix, e.g. biwi_hotel) out of the fold's train and val and score it in the test scene's place",
    )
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
