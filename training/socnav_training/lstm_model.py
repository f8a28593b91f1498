"""LSTM encoder–decoder pedestrian forecaster with its normalisation inside the graph.

I/O contract (``socnav-forecast/1``, see ``models/lstm/README.md``):

- input  ``obs_xy``     float32 ``[agents, 8, 2]``: the last 8 positions of each agent, oldest
  first, 0.4 s apart, world frame, metres.
- output ``pred_xy``    float32 ``[agents, 12, 2]``: positions 0.4 s, 0.8 s, … 4.8 s after the
  last observation, world frame, metres.
- output ``pred_sigma`` float32 ``[agents, 12]``: isotropic standard deviation of each predicted
  position, metres.

Inside, each track is moved to its last observed position and rotated so that its last
displacement points along +x (a standing agent keeps the world axes). The encoder reads the 7
observed displacements and positions in that frame; the decoder unrolls 12 steps, each predicting
the correction to the constant-velocity position ``k · (last displacement)`` (not to the previous
prediction, so errors do not accumulate), and a σ. An untrained head is exactly constant velocity.
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

OBS_LEN = 8
PRED_LEN = 12
MIN_SPEED_M = 1e-2  # per-step displacement under which the heading is undefined
SIGMA_FLOOR_M = 1e-2


class LstmForecaster(nn.Module):
    def __init__(self, hidden: int = 64, embed: int = 32, pred_len: int = PRED_LEN):
        super().__init__()
        self.pred_len = pred_len
        self.embed = nn.Linear(4, embed)
        self.encoder = nn.LSTM(embed, hidden, batch_first=True)
        self.decoder = nn.LSTMCell(embed, hidden)
        self.head = nn.Linear(hidden, 3)
        nn.init.zeros_(self.head.weight)
        nn.init.zeros_(self.head.bias)

    @staticmethod
    def frame(obs_xy: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Origin ``[N,2]`` and heading cos/sin ``[N]`` of each track's local frame."""
        origin = obs_xy[:, -1, :]
        v = obs_xy[:, -1, :] - obs_xy[:, -2, :]
        speed = torch.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1])
        moving = speed > MIN_SPEED_M
        safe = torch.where(moving, speed, torch.ones_like(speed))
        cos = torch.where(moving, v[:, 0] / safe, torch.ones_like(speed))
        sin = torch.where(moving, v[:, 1] / safe, torch.zeros_like(speed))
        return origin, cos, sin

    def forward(self, obs_xy: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        origin, cos, sin = self.frame(obs_xy)
        rel = obs_xy - origin[:, None, :]
        c, s = cos[:, None], sin[:, None]
        local = torch.stack((c * rel[..., 0] + s * rel[..., 1], -s * rel[..., 0] + c * rel[..., 1]), dim=-1)
        disp = local[:, 1:, :] - local[:, :-1, :]
        _, (h, cell) = self.encoder(F.relu(self.embed(torch.cat((disp, local[:, 1:, :]), dim=-1))))
        h, cell = h[0], cell[0]
        # Constant velocity in the local frame: k·(last displacement); the decoder corrects it.
        last = disp[:, -1, :]
        position, step = torch.zeros_like(last), last
        positions, raw_sigma = [], []
        for k in range(1, self.pred_len + 1):
            h, cell = self.decoder(F.relu(self.embed(torch.cat((step, position), dim=-1))), (h, cell))
            out = self.head(h)
            new_position = k * last + out[:, :2]
            step, position = new_position - position, new_position
            positions.append(position)
            raw_sigma.append(out[:, 2])
        local_pred = torch.stack(positions, dim=1)
        sigma = F.softplus(torch.stack(raw_sigma, dim=1) - 1.0) + SIGMA_FLOOR_M
        # Back to the world frame.
        x = c * local_pred[..., 0] - s * local_pred[..., 1]
        y = s * local_pred[..., 0] + c * local_pred[..., 1]
        pred_xy = torch.stack((x, y), dim=-1) + origin[:, None, :]
        return pred_xy, sigma


def gaussian_nll(pred_xy: torch.Tensor, sigma: torch.Tensor, truth: torch.Tensor) -> torch.Tensor:
    """Negative log-likelihood of ``truth`` under isotropic 2-D Gaussians (constant dropped)."""
    sq = ((pred_xy - truth) ** 2).sum(-1)
    return (2.0 * torch.log(sigma) + sq / (2.0 * sigma * sigma)).mean()
