"""Reader for demonstration folders written by ``socnav demos SPEC --out DIR`` (``socnav-demos/1``);
``load_many`` mixes several (ETH/UCY walkers and expert demonstrations, say).

``DIR/manifest.json`` names the kind, image shape and coordinate scale; ``DIR/<split>/images.u8``
is ``[N, channels, side, side]`` (pixel · 255), ``paths.f32`` ``[N, points, 2]``, ``goals.f32``
``[N, 2]`` and, for
``eth-ucy``, ``cv_paths.f32`` the constant-velocity path in the same frame.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass

import numpy as np


@dataclass
class Split:
    images: np.ndarray  # [N, C, S, S] float32 in [0, 1]
    paths: np.ndarray  # [N, P, 2] float32
    goals: np.ndarray  # [N, 2] float32
    cv_paths: np.ndarray | None
    previous: np.ndarray | None = None  # [N, 2]: where the walker was one step before
    people: np.ndarray | None = None  # [N, K, 5]: the nearest others (x, y, vx, vy, 1)

    def __len__(self) -> int:
        return self.paths.shape[0]


@dataclass
class Demos:
    manifest: dict
    splits: dict[str, Split]

    @property
    def kind(self) -> str:
        return self.manifest["kind"]

    @property
    def conditioning(self) -> str:
        """``endpoints`` (start at t = 0 and end at t = 1 known) or ``previous+start`` (the position
        one step before at t = −1/(points − 1), the start, and the goal)."""
        return self.manifest.get("conditioning", "endpoints")

    @property
    def coordinate_scale(self) -> float:
        return float(self.manifest["coordinate_scale"])


def load(directory: str) -> Demos:
    path = os.path.join(directory, "manifest.json")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path} not found: write demonstrations with `socnav demos SPEC --out {directory}`")
    with open(path, encoding="utf-8") as f:
        manifest = json.load(f)
    if manifest.get("format") != "socnav-demos/1":
        raise ValueError(f"{path}: format {manifest.get('format')!r}, expected 'socnav-demos/1'")
    c, s, p = manifest["image"]["channels"], manifest["image"]["side"], manifest["points"]
    splits = {}
    for name, info in manifest["splits"].items():
        n = info["count"]
        folder = os.path.join(directory, name)
        images = np.fromfile(os.path.join(folder, "images.u8"), dtype=np.uint8).reshape(n, c, s, s)
        paths = np.fromfile(os.path.join(folder, "paths.f32"), dtype="<f4").reshape(n, p, 2)
        goals = np.fromfile(os.path.join(folder, "goals.f32"), dtype="<f4").reshape(n, 2)
        cv_file = os.path.join(folder, "cv_paths.f32")
        cv = np.fromfile(cv_file, dtype="<f4").reshape(n, p, 2) if os.path.isfile(cv_file) else None
        prev_file = os.path.join(folder, "previous.f32")
        prev = np.fromfile(prev_file, dtype="<f4").reshape(n, 2) if os.path.isfile(prev_file) else None
        people_file = os.path.join(folder, "people.f32")
        k = manifest.get("nearest_people", 0)
        people = np.fromfile(people_file, dtype="<f4").reshape(n, k, 5) if k and os.path.isfile(people_file) else None
        splits[name] = Split(
            images=images.astype(np.float32) / 255.0, paths=paths, goals=goals, cv_paths=cv, previous=prev, people=people
        )
    return Demos(manifest=manifest, splits=splits)


def concat(splits: list[Split]) -> Split:
    """One split holding every demonstration of ``splits``, in order (same shapes required)."""
    def cat(name: str):
        parts = [getattr(s, name) for s in splits]
        return None if any(p is None for p in parts) else np.concatenate(parts)

    return Split(images=cat("images"), paths=cat("paths"), goals=cat("goals"), cv_paths=cat("cv_paths"), previous=cat("previous"), people=cat("people"))


def load_many(directories: list[str]) -> tuple[Demos, list[Demos]]:
    """Several demonstration folders as one: train and val concatenated, the first's manifest;
    the folders must agree on image, points, horizon, conditioning and coordinate scale.
    Returns the merged set and each folder's own."""
    each = [load(d) for d in directories]
    first = each[0].manifest
    for d, m in zip(directories[1:], (e.manifest for e in each[1:])):
        for key in ("image", "points", "conditioning", "coordinate_scale", "horizon_s", "nearest_people"):
            if key in ("image",):
                same = all(m[key].get(k) == first[key].get(k) for k in ("channels", "side", "resolution_m", "behind_m"))
            else:
                same = m.get(key) == first.get(key)
            if not same:
                raise ValueError(f"{d}: `{key}` differs from {directories[0]}'s; these demonstrations cannot be mixed")
    splits = {name: concat([e.splits[name] for e in each if name in e.splits]) for name in ("train", "val")}
    if "test" in each[0].splits:
        splits["test"] = each[0].splits["test"]
    manifest = dict(first, sources=[{"folder": d, "kind": e.kind, "splits": e.manifest["splits"]} for d, e in zip(directories, each)])
    return Demos(manifest=manifest, splits=splits), each
