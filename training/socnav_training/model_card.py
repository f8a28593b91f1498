"""Prints the per-fold table of the model card from ``<dir>/<scene>.json`` (written by training).

    python -m socnav_training.model_card ../models/lstm
"""

from __future__ import annotations

import json
import os
import sys

from .eth_ucy import SCENES


def table(directory: str) -> str:
    rows = ["| held-out scene | train / val / test windows | epochs (best) | minutes | val ADE / FDE | test ADE / FDE | constant velocity |", "|---|---|---|---|---|---|---|"]
    sums = [0.0, 0.0, 0.0, 0.0]
    for scene in SCENES:
        with open(os.path.join(directory, f"{scene}.json"), encoding="utf-8") as f:
            r = json.load(f)
        rows.append(
            f"| {scene} | {r['train_windows']} / {r['val_windows']} / {r['test_windows']} | {r['epochs_run']} ({r['best_epoch']}) "
            f"| {r['train_minutes']:.1f} | {r['val_ade_m']:.3f} / {r['val_fde_m']:.3f} | **{r['test_ade_m']:.3f} / {r['test_fde_m']:.3f}** "
            f"| {r['cv_test_ade_m']:.3f} / {r['cv_test_fde_m']:.3f} |"
        )
        for i, key in enumerate(("test_ade_m", "test_fde_m", "cv_test_ade_m", "cv_test_fde_m")):
            sums[i] += r[key] / len(SCENES)
    rows.append(f"| **mean** | | | | | **{sums[0]:.3f} / {sums[1]:.3f}** | {sums[2]:.3f} / {sums[3]:.3f} |")
    return "\n".join(rows)


if __name__ == "__main__":
    print(table(sys.argv[1] if len(sys.argv) > 1 else "models/lstm"))
