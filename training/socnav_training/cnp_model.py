"""CNN-CNP: a Conditional Neural Process conditioned on a CNN encoding of the surroundings.

I/O contract ``socnav-cnp/1`` (see ``models/cnp/README.md``), all float32:

- ``image``        ``[B, C, S, S]``  the planner's image (``socnav_social_cnp::image``), in [0, 1];
  or, in the vector variant, ``people`` ``[B, K, 5]``: the K nearest people ``(x, y, vx, vy, 1)``
  in the robot's frame (m, m/s), zeros where there are fewer
- ``context``      ``[B, K, 3]``     context points ``(t, x, y)``: t ∈ [0, 1], x/y in the demos'
  units (metres in the robot's frame for eth-ucy, grid cells for the bars task)
- ``context_mask`` ``[B, K]``        1 for real context points, 0 for padding
- ``goal``         ``[B, 2]``        where the path ends, same units
- ``query_t``      ``[B, Q]``        instants to predict, ∈ [0, 1]
- outputs ``mean`` ``[B, Q, 2]`` and ``sigma`` ``[B, Q, 2]`` (per-axis standard deviation), same units

The CNN (stride-2 convolutions, flattened, a linear layer) maps the image to γ (the vector
variant: an MLP over the flattened people); the encoder embeds each context tuple ``(t, x, y, goal, γ)``; the
embeddings are averaged with the mask; the query network maps (average, t) to μ and
σ = softplus(·) + ε. Coordinates are divided by the demos' ``coordinate_scale`` inside.
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

SIZES = {
    # A CPU default that trains in minutes on 2 cores.
    "cpu": {"conv": (16, 32, 64), "gamma": 32, "width": 128},
    # The paper's: conv 256/128/64 on 32×32 RGB, MLPs of width 256.
    "paper": {"conv": (256, 128, 64), "gamma": 64, "width": 256},
}
SIGMA_FLOOR = 1e-3


def mlp(sizes: list[int]) -> nn.Sequential:
    layers: list[nn.Module] = []
    for a, b in zip(sizes[:-1], sizes[1:]):
        layers += [nn.Linear(a, b), nn.ReLU()]
    return nn.Sequential(*layers[:-1])


class CnnCnp(nn.Module):
    def __init__(self, channels: int, side: int, coordinate_scale: float, size: str = "cpu", people: int = 0):
        """``people > 0`` makes the vector variant (the ``people`` input instead of ``image``)."""
        super().__init__()
        cfg = SIZES[size]
        self.people = people
        if people:
            self.surroundings = mlp([5 * people, cfg["width"], cfg["width"], cfg["gamma"]])
        else:
            convs, c_in = [], channels
            for c_out in cfg["conv"]:
                convs += [nn.Conv2d(c_in, c_out, 3, stride=2, padding=1), nn.ReLU()]
                c_in = c_out
            # Flattened, not pooled: where an obstacle or a person is matters.
            with torch.no_grad():
                features = nn.Sequential(*convs)(torch.zeros(1, channels, side, side)).numel()
            self.surroundings = nn.Sequential(*convs, nn.Flatten(1), nn.Linear(features, cfg["gamma"]))
        w = cfg["width"]
        self.encoder = mlp([3 + 2 + cfg["gamma"], w, w, w])
        self.query = mlp([w + 1, w, w, 4])
        self.register_buffer("scale", torch.tensor(float(coordinate_scale)))

    def forward(self, context, context_mask, goal, query_t, surroundings):
        """``surroundings`` is the image, or the people in the vector variant."""
        if self.people:
            people = surroundings * torch.tensor([1.0 / 8.0, 1.0 / 8.0, 1.0, 1.0, 1.0])
            gamma = self.surroundings(torch.flatten(people, 1))
        else:
            gamma = self.surroundings(surroundings)  # [B, G]
        k = context.shape[1]
        ctx = torch.cat(
            (
                context[..., :1],
                context[..., 1:] / self.scale,
                (goal / self.scale)[:, None, :].expand(-1, k, -1),
                gamma[:, None, :].expand(-1, k, -1),
            ),
            dim=-1,
        )
        r = self.encoder(ctx)
        m = context_mask[..., None]
        avg = (r * m).sum(1) / m.sum(1).clamp(min=1.0)
        q = query_t.shape[1]
        out = self.query(torch.cat((avg[:, None, :].expand(-1, q, -1), query_t[..., None]), dim=-1))
        mean = out[..., :2] * self.scale
        sigma = (F.softplus(out[..., 2:]) + SIGMA_FLOOR) * self.scale
        return mean, sigma


def gaussian_nll(mean, sigma, truth):
    """Per-axis Gaussian NLL (constant dropped), averaged."""
    return (torch.log(sigma) + 0.5 * ((truth - mean) / sigma) ** 2).mean()
