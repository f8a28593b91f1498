"""A short training run on a synthetic fold, its ONNX export and ONNX Runtime ↔ PyTorch parity."""

import json
import os
import tempfile
import unittest

import numpy as np
import onnxruntime
import torch

from socnav_training import eth_ucy, train_lstm
from socnav_training.lstm_model import LstmForecaster


def write_walks(path: str, seed: int, walkers: int = 6, frames: int = 60) -> None:
    """Walkers on gently curving lines, 0.4 s apart, in the 4-column format."""
    with open(path, "w", encoding="utf-8") as f:
        for frame in range(frames):
            for ped in range(walkers):
                speed, curve = 0.3 + 0.05 * ped, 0.02 * (ped - walkers / 2)
                heading = curve * frame + 0.1 * seed
                x = speed * frame * np.cos(heading) + ped
                y = speed * frame * np.sin(heading) - ped
                f.write(f"{frame * 10}\t{ped}\t{x:.4f}\t{y:.4f}\n")


class TrainExportTest(unittest.TestCase):
    def test_few_steps_then_export_and_parity(self):
        with tempfile.TemporaryDirectory() as root:
            for scene in eth_ucy.SCENES:
                for split in ("train", "val", "test"):
                    os.makedirs(os.path.join(root, scene, split))
                    write_walks(os.path.join(root, scene, split, "walks.txt"), seed=len(split))
            out = os.path.join(root, "models")
            args = train_lstm.parser().parse_args(
                ["--data", root, "--scene", "hotel", "--out", out, "--epochs", "2", "--max-steps", "5", "--threads", "1"]
            )
            report = train_lstm.train(args)
            self.assertEqual(report["scene"], "hotel")
            self.assertTrue(np.isfinite(report["test_ade_m"]))

            onnx_path = os.path.join(out, "hotel.onnx")
            self.assertLess(os.path.getsize(onnx_path), 2_000_000)
            session = onnxruntime.InferenceSession(onnx_path)
            self.assertEqual([i.name for i in session.get_inputs()], ["obs_xy"])
            self.assertEqual([o.name for o in session.get_outputs()], ["pred_xy", "pred_sigma"])
            meta = session.get_modelmeta().custom_metadata_map
            self.assertEqual(meta["socnav.contract"], "socnav-forecast/1")
            self.assertEqual(float(meta["socnav.dt_s"]), 0.4)

            with open(os.path.join(out, "hotel.parity.json"), encoding="utf-8") as f:
                parity = json.load(f)
            obs = np.asarray(parity["obs_xy"]["data"], dtype=np.float32).reshape(parity["obs_xy"]["shape"])
            pred, sigma = session.run(None, {"obs_xy": obs})
            np.testing.assert_allclose(pred.ravel(), parity["pred_xy"]["data"], atol=1e-5)
            np.testing.assert_allclose(sigma.ravel(), parity["pred_sigma"]["data"], atol=1e-5)
            # The rows are one scene: reordering the agents reorders the outputs, nothing else.
            flipped, _ = session.run(None, {"obs_xy": obs[::-1].copy()})
            np.testing.assert_allclose(flipped[::-1], pred, atol=1e-5)
            # Any scene size, a single agent included.
            single, _ = session.run(None, {"obs_xy": obs[2:3]})
            self.assertEqual(single.shape, (1, 12, 2))

    def test_inner_test_leaves_its_recording_out_and_never_reads_the_test_scene(self):
        with tempfile.TemporaryDirectory() as root:
            for split in ("train", "val"):
                os.makedirs(os.path.join(root, "hotel", split))
                write_walks(os.path.join(root, "hotel", split, "walks.txt"), seed=1)
                write_walks(os.path.join(root, "hotel", split, f"biwi_eth_{split}.txt"), seed=2, walkers=3)
            # No hotel/test folder: nested validation must not need it.
            args = train_lstm.parser().parse_args(["--data", root, "--scene", "hotel", "--inner-test", "biwi_eth"])
            kept = train_lstm.split_windows(args, "train")
            everything = eth_ucy.load_dir(os.path.join(root, "hotel", "train"))
            self.assertEqual(len(kept), len(eth_ucy.load_files([os.path.join(root, "hotel", "train", "walks.txt")])))
            self.assertLess(len(kept), len(everything))
            inner = train_lstm.inner_test_windows(args)
            biwi = [os.path.join(root, "hotel", s, f"biwi_eth_{s}.txt") for s in ("train", "val")]
            self.assertEqual(len(inner), len(eth_ucy.load_files(biwi)))
            args.inner_test = "nobody"
            with self.assertRaises(SystemExit):
                train_lstm.inner_test_windows(args)


class NoiseTest(unittest.TestCase):
    def test_track_noise_draws_one_level_per_track_on_its_share(self):
        generator = torch.Generator().manual_seed(0)
        shape = torch.Size((64, 8, 8, 2))
        self.assertEqual(float(train_lstm.track_noise(shape, 0.05, 0.0, generator).abs().max()), 0.0)
        noise = train_lstm.track_noise(shape, 0.05, 0.5, generator)
        per_track = noise.reshape(64 * 8, -1).std(dim=1)
        clean = float((per_track == 0).float().mean())
        self.assertGreater(clean, 0.4)
        self.assertLess(clean, 0.6)
        self.assertLess(float(per_track.max()), 0.05 * 2)
        noisy = per_track[per_track > 0]
        self.assertGreater(float(noisy.max() - noisy.min()), 0.02)  # levels differ between tracks


class ModelTest(unittest.TestCase):
    def test_social_variants_are_permutation_equivariant(self):
        for social in ("max-pool", "attention"):
            with self.subTest(social=social):
                torch.manual_seed(1)
                model = LstmForecaster(social=social)
                obs = torch.cumsum(torch.rand(5, 8, 2) * 0.4, dim=1)
                # Untrained, the neighbours' layer is zero: the non-social model exactly.
                plain = LstmForecaster(social="none")
                plain.load_state_dict({k: v for k, v in model.state_dict().items() if k in plain.state_dict()})
                np.testing.assert_allclose(model(obs)[0].detach().numpy(), plain(obs)[0].detach().numpy(), atol=1e-6)
                for p in model.parameters():
                    torch.nn.init.normal_(p, std=0.1)
                pred, _ = model(obs)
                flipped, _ = model(obs.flip(0))
                np.testing.assert_allclose(flipped.flip(0).detach().numpy(), pred.detach().numpy(), atol=1e-5)
                # Neighbours matter: the first agent alone is predicted differently, and alone
                # it is still defined (attention has its "nobody" slot).
                alone, sigma = model(obs[:1])
                self.assertTrue(bool(torch.isfinite(alone).all() and torch.isfinite(sigma).all()))
                self.assertGreater(float((alone - pred[:1]).abs().max()), 1e-4)
                # Padding slots (mask 0) change nothing for the real agents.
                padded = torch.cat((obs, obs[:2] + 1e3))[None]
                mask = torch.tensor([[1.0] * 5 + [0.0] * 2])
                with_pad, _ = model.forward_scenes(padded, mask)
                np.testing.assert_allclose(with_pad[0, :5].detach().numpy(), pred.detach().numpy(), atol=1e-4)

    def test_untrained_model_is_constant_velocity(self):
        for decoder in ("mlp", "lstm"):
            model = LstmForecaster(decoder=decoder)
            obs = torch.tensor([[[0.4 * k, 0.1 * k] for k in range(8)], [[1.0, 2.0]] * 8], dtype=torch.float32)
            pred, sigma = model(obs)
            cv = eth_ucy.constant_velocity(obs.numpy().astype(np.float64))
            np.testing.assert_allclose(pred.detach().numpy(), cv, atol=1e-5)
            self.assertTrue(bool((sigma > 0).all()))

    def test_untrained_blend_anchor_is_nearly_constant_velocity(self):
        # Its gate starts with all but softmax([8, 0, …]) ≈ 0.2 % of the weight on the last step.
        model = LstmForecaster(anchor="blend")
        obs = torch.tensor([[[0.4 * k, 0.1 * k * k * 0.1] for k in range(8)], [[1.0, 2.0]] * 8], dtype=torch.float32)
        pred, _ = model(obs)
        cv = eth_ucy.constant_velocity(obs.numpy().astype(np.float64))
        np.testing.assert_allclose(pred.detach().numpy(), cv, atol=0.01)
        # Trained to the other end, it is the mean displacement of all seven steps.
        with torch.no_grad():
            model.blend.bias.copy_(torch.tensor([0.0] * 6 + [30.0]))
        pred, _ = model(obs)
        mean_step = (obs[:, -1] - obs[:, 0]) / 7
        expected = obs[:, -1:, :] + mean_step[:, None, :] * torch.arange(1, 13, dtype=torch.float32)[None, :, None]
        np.testing.assert_allclose(pred.detach().numpy(), expected.numpy(), atol=1e-4)

    def test_rotation_equivariant(self):
        for decoder, anchor in (("mlp", "last"), ("lstm", "last"), ("lstm", "blend")):
            torch.manual_seed(0)
            model = LstmForecaster(decoder=decoder, social="attention", anchor=anchor)
            for p in model.parameters():
                torch.nn.init.normal_(p, std=0.1)
            obs = torch.cumsum(torch.rand(4, 8, 2) * 0.4, dim=1)
            c, s = np.cos(0.7), np.sin(0.7)
            rot = torch.tensor([[c, -s], [s, c]], dtype=torch.float32)
            pred, _ = model(obs)
            pred_rot, _ = model(obs @ rot.T)
            np.testing.assert_allclose((pred @ rot.T).detach().numpy(), pred_rot.detach().numpy(), atol=1e-4)


if __name__ == "__main__":
    unittest.main()
