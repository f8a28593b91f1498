"""ETH/UCY loader with the Social-GAN protocol.

Files have four whitespace-separated columns, ``frame ped x y`` (metres; frames 0.4 s apart).
A window is ``obs_len + pred_len`` consecutive *frame indices* of a file (gaps in frame ids are
not bridged differently from Social-GAN: it walks the sorted list of frame ids). A pedestrian
belongs to a window when it appears in all of its frames; a window is kept when more than one
pedestrian does (Social-GAN's ``num_peds_considered > min_ped`` with ``min_ped = 1``).
Coordinates are rounded to 4 decimals, as Social-GAN does. The Rust reader
(``socnav_datasets::eth_ucy``) implements the same rules; both are tested on the same tiny file.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

SCENES = ("eth", "hotel", "univ", "zara1", "zara2")
OBS_LEN = 8
PRED_LEN = 12
DT_S = 0.4


@dataclass
class Windows:
    """All windows of a set of files.

    ``traj[i]`` is pedestrian-window ``i``'s ``obs_len + pred_len`` positions (world metres);
    ``seq_start[j]:seq_start[j+1]`` are the pedestrians of window ``j`` (each other's neighbours).
    """

    traj: np.ndarray  # [N, T, 2] float64
    seq_start: np.ndarray  # [W + 1] int64

    @property
    def obs(self) -> np.ndarray:
        return self.traj[:, :OBS_LEN]

    @property
    def pred(self) -> np.ndarray:
        return self.traj[:, OBS_LEN:]

    def __len__(self) -> int:
        return self.traj.shape[0]


def read_file(path: str) -> np.ndarray:
    """Rows ``[frame, ped, x, y]`` of one file, as float64."""
    rows = []
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, start=1):
            fields = line.split()
            if not fields:
                continue
            if len(fields) != 4:
                raise ValueError(f"{path}:{number}: expected 4 columns (frame ped x y), got {len(fields)}")
            try:
                rows.append([float(v) for v in fields])
            except ValueError as e:
                raise ValueError(f"{path}:{number}: {e}") from None
    return np.asarray(rows, dtype=np.float64).reshape(-1, 4)


def windows_of_rows(rows: np.ndarray, obs_len: int = OBS_LEN, pred_len: int = PRED_LEN) -> Windows:
    """Social-GAN windows (skip 1) of one recording."""
    seq_len = obs_len + pred_len
    frames = np.unique(rows[:, 0])
    by_frame = [rows[rows[:, 0] == f] for f in frames]
    trajs: list[np.ndarray] = []
    starts = [0]
    for idx in range(0, len(frames) - seq_len + 1):
        chunk = np.concatenate(by_frame[idx : idx + seq_len], axis=0)
        found = []
        for ped in np.unique(chunk[:, 1]):
            ped_rows = chunk[chunk[:, 1] == ped]
            if ped_rows.shape[0] != seq_len:
                continue
            found.append(np.around(ped_rows[:, 2:4], decimals=4))
        if len(found) > 1:
            trajs.extend(found)
            starts.append(starts[-1] + len(found))
    traj = np.stack(trajs) if trajs else np.zeros((0, seq_len, 2))
    return Windows(traj=traj, seq_start=np.asarray(starts, dtype=np.int64))


def txt_files(directory: str) -> list[str]:
    """The paths of a folder's ``*.txt`` files, sorted by name."""
    return [os.path.join(directory, n) for n in sorted(os.listdir(directory)) if n.endswith(".txt")]


def load_dir(directory: str, obs_len: int = OBS_LEN, pred_len: int = PRED_LEN) -> Windows:
    """Windows of every ``*.txt`` file of a folder (sorted by name)."""
    paths = txt_files(directory)
    if not paths:
        raise FileNotFoundError(f"{directory}: no .txt trajectory files")
    return load_files(paths, obs_len, pred_len)


def all_recording_parts(data_root: str, split: str) -> list[str]:
    """Every recording's ``split`` part (train or val) once: each fold's folder holds the parts
    of the other scenes' recordings, so each file name appears in four folds; the first is kept."""
    seen: dict[str, str] = {}
    for scene in SCENES:
        for path in txt_files(os.path.join(data_root, scene, split)):
            seen.setdefault(os.path.basename(path), path)
    return [seen[n] for n in sorted(seen)]


def load_files(paths: list[str], obs_len: int = OBS_LEN, pred_len: int = PRED_LEN) -> Windows:
    """Windows of the files ``paths``, in that order."""
    if not paths:
        raise FileNotFoundError("no .txt trajectory files")
    parts = [windows_of_rows(read_file(p), obs_len, pred_len) for p in paths]
    traj = np.concatenate([p.traj for p in parts], axis=0)
    starts = [0]
    for p in parts:
        base = starts[-1]
        starts.extend(base + int(s) for s in p.seq_start[1:])
    return Windows(traj=traj, seq_start=np.asarray(starts, dtype=np.int64))


def load_split(data_root: str, scene: str, split: str) -> Windows:
    """``split`` ∈ {train, val, test} of leave-one-out fold ``scene``."""
    if scene not in SCENES:
        raise ValueError(f"unknown scene {scene!r}; expected one of {', '.join(SCENES)}")
    return load_dir(os.path.join(data_root, scene, split))


def constant_velocity(obs: np.ndarray, pred_len: int = PRED_LEN) -> np.ndarray:
    """The constant-velocity baseline: the last observed displacement, repeated."""
    v = obs[:, -1] - obs[:, -2]
    k = np.arange(1, pred_len + 1, dtype=obs.dtype)[None, :, None]
    return obs[:, -1:, :] + k * v[:, None, :]


def ade_fde(pred: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    """Mean displacement error over all points and at the last point, m."""
    err = np.linalg.norm(pred - truth, axis=-1)
    return float(err.mean()), float(err[:, -1].mean())
