"""LSTM encoder–decoder pedestrian forecaster with its normalisation inside the graph.

I/O contract (``socnav-forecast/1``, see ``models/lstm/README.md``):

- input  ``obs_xy``     float32 ``[agents, 8, 2]``: the last 8 positions of each agent of one
  scene (everybody tracked at this instant), oldest first, 0.4 s apart, world frame, metres.
- output ``pred_xy``    float32 ``[agents, 12, 2]``: positions 0.4 s, 0.8 s, … 4.8 s after the
  last observation, world frame, metres.
- output ``pred_sigma`` float32 ``[agents, 12]``: isotropic standard deviation of each predicted
  position, metres.

Inside, each track is moved to its last observed position and rotated so that its last
displacement points along +x (a standing agent keeps the world axes). The encoder reads the 7
observed displacements and positions in that frame. With ``social=True`` every agent also pools
(max over neighbours) an embedding of each other agent's position and velocity relative to it,
in its own frame; the pooled vector is added to the decoder's initial state. The decoder
unrolls 12 steps, each predicting the correction to the constant-velocity position
``k · (last displacement)`` (not to the previous prediction, so errors do not accumulate), and a
σ. An untrained head is exactly constant velocity.
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

OBS_LEN = 8
PRED_LEN = 12
MIN_SPEED_M = 1e-2  # per-step displacement under which the heading is undefined
SIGMA_FLOOR_M = 1e-2


def heading_frame(obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Origin ``[..., 2]`` and heading cos/sin ``[...]`` of each track ``[..., T, 2]``."""
    origin = obs[..., -1, :]
    v = obs[..., -1, :] - obs[..., -2, :]
    speed = torch.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1])
    moving = speed > MIN_SPEED_M
    safe = torch.where(moving, speed, torch.ones_like(speed))
    cos = torch.where(moving, v[..., 0] / safe, torch.ones_like(speed))
    sin = torch.where(moving, v[..., 1] / safe, torch.zeros_like(speed))
    return origin, cos, sin


def to_local(xy: torch.Tensor, cos: torch.Tensor, sin: torch.Tensor) -> torch.Tensor:
    """Rotates vectors ``[..., 2]`` by −heading (``cos``/``sin`` broadcast over ``...``)."""
    return torch.stack((cos * xy[..., 0] + sin * xy[..., 1], -sin * xy[..., 0] + cos * xy[..., 1]), dim=-1)


class LstmForecaster(nn.Module):
    def __init__(self, hidden: int = 64, embed: int = 32, pred_len: int = PRED_LEN, social: bool = False):
        super().__init__()
        self.pred_len = pred_len
        self.social = social
        self.embed = nn.Linear(4, embed)
        self.encoder = nn.LSTM(embed, hidden, batch_first=True)
        self.decoder = nn.LSTMCell(embed, hidden)
        self.head = nn.Linear(hidden, 3)
        nn.init.zeros_(self.head.weight)
        nn.init.zeros_(self.head.bias)
        if social:
            self.pair = nn.Sequential(nn.Linear(5, embed), nn.ReLU(), nn.Linear(embed, embed), nn.ReLU())
            self.pool_to_state = nn.Linear(embed, hidden)

    def forward(self, obs_xy: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """One scene: ``obs_xy [agents, T, 2]``."""
        mask = torch.ones_like(obs_xy[:, 0, 0])
        pred, sigma = self.forward_scenes(obs_xy[None], mask[None])
        return pred[0], sigma[0]

    def pooled_neighbours(self, obs: torch.Tensor, mask: torch.Tensor, cos, sin) -> torch.Tensor:
        """``[B, N, embed]``: max over the other valid agents of the pair embedding."""
        p = obs[:, :, -1, :]
        v = obs[:, :, -1, :] - obs[:, :, -2, :]
        rel_p = p[:, None, :, :] - p[:, :, None, :]  # [B, i, j, 2]: j relative to i
        rel_v = v[:, None, :, :] - v[:, :, None, :]
        c, s = cos[:, :, None], sin[:, :, None]
        lp, lv = to_local(rel_p, c, s), to_local(rel_v, c, s)
        dist = torch.sqrt((rel_p * rel_p).sum(-1, keepdim=True) + 1e-6)
        feats = torch.cat((lp, lv, dist), dim=-1)
        n = obs.shape[1]
        others = mask[:, :, None] * mask[:, None, :] * (1.0 - torch.eye(n, dtype=obs.dtype, device=obs.device))
        return (self.pair(feats) * others[..., None]).amax(dim=2)

    def forward_scenes(self, obs: torch.Tensor, mask: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Padded scenes: ``obs [B, N, T, 2]``, ``mask [B, N]`` (1 for real agents)."""
        b, n, t, _ = obs.shape
        origin, cos, sin = heading_frame(obs)
        local = to_local(obs - origin[:, :, None, :], cos[:, :, None], sin[:, :, None])
        disp = local[:, :, 1:, :] - local[:, :, :-1, :]
        steps_in = torch.cat((disp, local[:, :, 1:, :]), dim=-1).reshape(b * n, t - 1, 4)
        _, (h, cell) = self.encoder(F.relu(self.embed(steps_in)))
        h, cell = h[0], cell[0]
        if self.social:
            h = h + self.pool_to_state(self.pooled_neighbours(obs, mask, cos, sin)).reshape(b * n, -1)
        last = disp[:, :, -1, :].reshape(b * n, 2)
        position, step = torch.zeros_like(last), last
        positions, raw_sigma = [], []
        for k in range(1, self.pred_len + 1):
            h, cell = self.decoder(F.relu(self.embed(torch.cat((step, position), dim=-1))), (h, cell))
            out = self.head(h)
            new_position = k * last + out[:, :2]
            step, position = new_position - position, new_position
            positions.append(position)
            raw_sigma.append(out[:, 2])
        local_pred = torch.stack(positions, dim=1).reshape(b, n, self.pred_len, 2)
        sigma = F.softplus(torch.stack(raw_sigma, dim=1) - 1.0).reshape(b, n, self.pred_len) + SIGMA_FLOOR_M
        # Back to the world frame: rotate by +heading.
        world = to_local(local_pred, cos[:, :, None], -sin[:, :, None]) + origin[:, :, None, :]
        return world, sigma


def gaussian_nll(pred_xy: torch.Tensor, sigma: torch.Tensor, truth: torch.Tensor) -> torch.Tensor:
    """Negative log-likelihood of ``truth`` under isotropic 2-D Gaussians (constant dropped)."""
    sq = ((pred_xy - truth) ** 2).sum(-1)
    return (2.0 * torch.log(sigma) + sq / (2.0 * sigma * sigma)).mean()
