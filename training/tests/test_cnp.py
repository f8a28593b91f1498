"""The CNN-CNP: a short training run on a small demonstration folder in the ``socnav-demos/1``
format (written here the way ``socnav demos`` writes it), its ONNX export and ONNX Runtime ↔
PyTorch parity, and the masked mean over context points."""

import json
import os
import tempfile
import unittest

import numpy as np
import onnxruntime
import torch

from socnav_training import demos, train_cnp
from socnav_training.cnp_model import CnnCnp


def write_demos(root: str, n: int = 64, points: int = 13) -> None:
    rng = np.random.default_rng(0)
    manifest = {
        "format": "socnav-demos/1",
        "kind": "eth-ucy",
        "coordinate_scale": 8.0,
        "image": {"channels": 3, "side": 32, "resolution_m": 0.5, "behind_m": 4.0},
        "points": points,
        "horizon_s": 4.8,
        "splits": {s: {"count": n} for s in ("train", "val", "test")},
        "conditioning": "previous+start",
        "nearest_people": 4,
        "spec": {"forecasts": True},
    }
    with open(os.path.join(root, "manifest.json"), "w", encoding="utf-8") as f:
        json.dump(manifest, f)
    t = np.linspace(0, 1, points)
    for split in ("train", "val", "test"):
        os.makedirs(os.path.join(root, split))
        images = (rng.random((n, 3, 32, 32)) > 0.97).astype(np.uint8) * 255
        goal = rng.uniform(3, 6, size=(n, 1, 2)) * np.array([1.0, 0.3])
        paths = (goal * t[None, :, None]).astype("<f4")
        images.tofile(os.path.join(root, split, "images.u8"))
        paths.tofile(os.path.join(root, split, "paths.f32"))
        paths.tofile(os.path.join(root, split, "cv_paths.f32"))
        (goal[:, 0] * 2.0).astype("<f4").tofile(os.path.join(root, split, "goals.f32"))
        (-paths[:, 1]).astype("<f4").tofile(os.path.join(root, split, "previous.f32"))
        rng.normal(size=(n, 4, 5)).astype("<f4").tofile(os.path.join(root, split, "people.f32"))


class CnpTest(unittest.TestCase):
    def test_short_training_export_and_parity(self):
        for surroundings in ("image", "people"):
            with self.subTest(surroundings=surroundings):
                self.train_and_check(surroundings)

    def train_and_check(self, surroundings):
        with tempfile.TemporaryDirectory() as root:
            data = os.path.join(root, "demos")
            os.makedirs(data)
            write_demos(data)
            self.assertEqual(len(demos.load(data).splits["train"]), 64)
            out = os.path.join(root, "models")
            args = train_cnp.parser().parse_args(
                ["--demos", data, "--out", out, "--name", "tiny", "--epochs", "2", "--batch", "16", "--threads", "1", "--surroundings", surroundings]
            )
            report = train_cnp.train(args)
            self.assertTrue(np.isfinite(report["test_ade_m"]))
            session = onnxruntime.InferenceSession(os.path.join(out, "tiny.onnx"))
            names = [i.name for i in session.get_inputs()]
            self.assertEqual(names, ["context", "context_mask", "goal", "query_t", surroundings])
            meta = session.get_modelmeta().custom_metadata_map
            self.assertEqual(meta["socnav.contract"], "socnav-cnp/1")
            self.assertEqual(meta["socnav.forecasts"], "true")
            self.assertEqual(meta["socnav.conditioning"], "previous+start")
            with open(os.path.join(out, "tiny.parity.json"), encoding="utf-8") as f:
                doc = json.load(f)
            feed = {n: np.asarray(doc[n]["data"], dtype=np.float32).reshape(doc[n]["shape"]) for n in names}
            mean, sigma = session.run(None, feed)
            np.testing.assert_allclose(mean.ravel(), doc["mean"]["data"], atol=1e-5)
            np.testing.assert_allclose(sigma.ravel(), doc["sigma"]["data"], atol=1e-5)

    def test_masked_context_points_change_nothing(self):
        torch.manual_seed(0)
        model = CnnCnp(3, 32, 8.0).eval()
        image = torch.rand(1, 3, 32, 32)
        context = torch.tensor([[[0.0, 0.0, 0.0], [1.0, 4.0, 1.0]]])
        goal = torch.tensor([[4.0, 1.0]])
        q = torch.linspace(0, 1, 5)[None]
        a, _ = model(context, torch.ones(1, 2), goal, q, image)
        padded = torch.cat((context, torch.tensor([[[0.5, 99.0, -99.0]]])), dim=1)
        b, _ = model(padded, torch.tensor([[1.0, 1.0, 0.0]]), goal, q, image)
        np.testing.assert_allclose(a.detach().numpy(), b.detach().numpy(), atol=1e-6)


if __name__ == "__main__":
    unittest.main()
