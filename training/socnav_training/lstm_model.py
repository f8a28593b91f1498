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
observed displacements and positions in that frame. Its neighbours, the other rows of the call,
are read one of two ways (``social``): ``"max-pool"`` pools (max over neighbours) an embedding of
each other agent's position and velocity relative to it, in its own frame; ``"attention"`` lets
the agent's encoder state attend, with several heads, over the same pair embeddings and a learned
"nobody" slot (so an agent alone attends to it). Either result is added to the decoder's initial
state through a layer that starts at zero, so an untrained social model is the non-social one;
``"none"`` (the ablation) reads no neighbour. The decoder predicts, for each of the 12 steps,
the correction to the constant-velocity position ``k · (last displacement)`` (not to the
previous prediction, so errors do not accumulate) and a σ: ``decoder="lstm"`` (the default)
step by step with an LSTM cell unrolled 12 times, each step reading the previous one;
``decoder="mlp"`` all 12 at once from the state through a two-layer perceptron — a few graph
nodes, cheaper to run, but on the eth fold its validation ADE stayed near constant velocity's
(0.445 against the LSTM decoder's 0.427). An untrained head is exactly constant velocity.
``anchor="blend"`` (measured, not shipped: ``models/lstm/README.md``) replaces the last displacement
in ``k · (last displacement)`` by a blend of the mean displacements of the last 1…7 steps, weighted
by a gate that reads the encoder state and the track's jitter (the RMS of its second differences),
so that a jittery track can be smoothed; untrained, the gate puts all but 0.2 % on the last step.
"""

from __future__ import annotations

import math

import torch
from torch import nn
from torch.nn import functional as F

OBS_LEN = 8
PRED_LEN = 12
MIN_SPEED_M = 1e-2  # per-step displacement under which the heading is undefined
SIGMA_FLOOR_M = 1e-2
JITTER_GAIN = 10.0  # per metre: a track's jitter (a few cm) read at order one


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


SOCIAL_MODES = ("none", "max-pool", "attention")
DECODERS = ("mlp", "lstm")
ANCHORS = ("last", "blend")


class LstmForecaster(nn.Module):
    def __init__(
        self,
        hidden: int = 64,
        embed: int = 32,
        pred_len: int = PRED_LEN,
        social: str = "none",
        heads: int = 4,
        decoder: str = "lstm",
        anchor: str = "last",
    ):
        super().__init__()
        if social not in SOCIAL_MODES:
            raise ValueError(f"social must be one of {SOCIAL_MODES}, not {social!r}")
        if decoder not in DECODERS:
            raise ValueError(f"decoder must be one of {DECODERS}, not {decoder!r}")
        self.decoder_kind = decoder
        if anchor not in ANCHORS:
            raise ValueError(f"anchor must be one of {ANCHORS}, not {anchor!r}")
        self.anchor = anchor
        if anchor == "blend":
            # Weights over the mean displacement of the last 1…7 steps, read from the encoder
            # state; they start (nearly) all on the last step: constant velocity.
            # The gate also reads the track's jitter (RMS of its second differences), and so
            # does the decoder's initial state (through a layer that starts at zero).
            self.blend = nn.Linear(hidden + 1, OBS_LEN - 1)
            nn.init.zeros_(self.blend.weight)
            with torch.no_grad():
                self.blend.bias.copy_(torch.tensor([8.0] + [0.0] * (OBS_LEN - 2)))
            self.jitter_to_state = nn.Linear(1, hidden)
            nn.init.zeros_(self.jitter_to_state.weight)
            nn.init.zeros_(self.jitter_to_state.bias)
        self.pred_len = pred_len
        self.social = social
        self.heads = heads
        self.head_dim = embed // heads
        self.embed = nn.Linear(4, embed)
        self.encoder = nn.LSTM(embed, hidden, batch_first=True)
        if decoder == "lstm":
            self.decoder = nn.LSTMCell(embed, hidden)
            self.head = nn.Linear(hidden, 3)
        else:
            self.decoder = nn.Sequential(nn.Linear(hidden, 2 * hidden), nn.ReLU())
            self.head = nn.Linear(2 * hidden, 3 * pred_len)
        nn.init.zeros_(self.head.weight)
        nn.init.zeros_(self.head.bias)
        # σ multiplies by this after training (the calibration on validation); 1 while training.
        self.register_buffer("sigma_scale", torch.ones(()))
        if social != "none":
            self.pair = nn.Sequential(nn.Linear(5, embed), nn.ReLU(), nn.Linear(embed, embed), nn.ReLU())
        if social == "max-pool":
            self.pool_to_state = nn.Linear(embed, hidden)
        if social == "attention":
            if embed % heads:
                raise ValueError(f"embed ({embed}) must be a multiple of heads ({heads})")
            self.query = nn.Linear(hidden, embed)
            self.key = nn.Linear(embed, embed)
            self.value = nn.Linear(embed, embed)
            self.nobody_key = nn.Parameter(torch.zeros(embed))
            self.nobody_value = nn.Parameter(torch.zeros(embed))
            self.pool_to_state = nn.Linear(embed, hidden)
        if social != "none":
            nn.init.zeros_(self.pool_to_state.weight)
            nn.init.zeros_(self.pool_to_state.bias)

    def forward(self, obs_xy: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """One scene: ``obs_xy [agents, T, 2]``."""
        mask = torch.ones_like(obs_xy[:, 0, 0])
        pred, sigma = self.forward_scenes(obs_xy[None], mask[None])
        return pred[0], sigma[0]

    def pair_embeddings(self, obs: torch.Tensor, mask: torch.Tensor, cos, sin) -> tuple[torch.Tensor, torch.Tensor]:
        """``[B, i, j, embed]``: agent j as agent i sees it (position, velocity, distance in i's
        frame); and ``[B, i, j]``: 1 where j is another real agent."""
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
        return self.pair(feats), others

    def neighbours(self, obs: torch.Tensor, mask: torch.Tensor, cos, sin, h: torch.Tensor) -> torch.Tensor:
        """``[B, N, hidden]``: what the neighbours add to each agent's encoder state ``h``."""
        pairs, others = self.pair_embeddings(obs, mask, cos, sin)
        if self.social == "max-pool":
            return self.pool_to_state((pairs * others[..., None]).amax(dim=2))
        b, n, _, e = pairs.shape
        d = self.head_dim
        q = self.query(h).reshape(b, n, 1, self.heads, d)
        k = torch.cat((self.key(pairs), self.nobody_key.expand(b, n, 1, e)), dim=2).reshape(b, n, n + 1, self.heads, d)
        v = torch.cat((self.value(pairs), self.nobody_value.expand(b, n, 1, e)), dim=2).reshape(b, n, n + 1, self.heads, d)
        scores = (q * k).sum(-1) / math.sqrt(d)  # [B, i, j, heads]
        allowed = torch.cat((others, torch.ones_like(others[:, :, :1])), dim=2)[..., None] > 0.5
        weights = torch.softmax(torch.where(allowed, scores, torch.full_like(scores, -1e9)), dim=2)
        attended = (weights[..., None] * v).sum(dim=2).reshape(b, n, e)
        return self.pool_to_state(attended)

    def forward_scenes(self, obs: torch.Tensor, mask: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Padded scenes: ``obs [B, N, T, 2]``, ``mask [B, N]`` (1 for real agents)."""
        b, n, t, _ = obs.shape
        origin, cos, sin = heading_frame(obs)
        local = to_local(obs - origin[:, :, None, :], cos[:, :, None], sin[:, :, None])
        disp = local[:, :, 1:, :] - local[:, :, :-1, :]
        steps_in = torch.cat((disp, local[:, :, 1:, :]), dim=-1).reshape(b * n, t - 1, 4)
        _, (h, cell) = self.encoder(F.relu(self.embed(steps_in)))
        h, cell = h[0], cell[0]
        if self.social != "none":
            h = h + self.neighbours(obs, mask, cos, sin, h.reshape(b, n, -1)).reshape(b * n, -1)
        last = disp[:, :, -1, :].reshape(b * n, 2)
        if self.anchor == "blend":
            flat = disp.reshape(b * n, t - 1, 2)
            # mean of the last m displacements, m = 1 … t−1: [B·N, t−1, 2]
            means = torch.stack([flat[:, t - 1 - m :, :].mean(dim=1) for m in range(1, t)], dim=1)
            second = flat[:, 1:, :] - flat[:, :-1, :]
            jitter = JITTER_GAIN * torch.sqrt((second * second).sum(-1).mean(-1, keepdim=True) + 1e-8)
            weights = torch.softmax(self.blend(torch.cat((h, jitter), dim=-1)), dim=-1)
            last = (weights[..., None] * means).sum(dim=1)
            h = h + self.jitter_to_state(jitter)
        if self.decoder_kind == "mlp":
            out = self.head(self.decoder(h)).reshape(b * n, self.pred_len, 3)
            k = torch.arange(1, self.pred_len + 1, dtype=obs.dtype, device=obs.device)[None, :, None]
            local_pred = (k * last[:, None, :] + out[..., :2]).reshape(b, n, self.pred_len, 2)
            raw_sigma = out[..., 2]
        else:
            position, step = torch.zeros_like(last), last
            positions, sigmas = [], []
            for k in range(1, self.pred_len + 1):
                h, cell = self.decoder(F.relu(self.embed(torch.cat((step, position), dim=-1))), (h, cell))
                out = self.head(h)
                new_position = k * last + out[:, :2]
                step, position = new_position - position, new_position
                positions.append(position)
                sigmas.append(out[:, 2])
            local_pred = torch.stack(positions, dim=1).reshape(b, n, self.pred_len, 2)
            raw_sigma = torch.stack(sigmas, dim=1)
        raw = F.softplus(raw_sigma - 1.0).reshape(b, n, self.pred_len) + SIGMA_FLOOR_M
        sigma = raw * self.sigma_scale
        # Back to the world frame: rotate by +heading.
        world = to_local(local_pred, cos[:, :, None], -sin[:, :, None]) + origin[:, :, None, :]
        return world, sigma


def gaussian_nll(pred_xy: torch.Tensor, sigma: torch.Tensor, truth: torch.Tensor) -> torch.Tensor:
    """Negative log-likelihood of ``truth`` under isotropic 2-D Gaussians (constant dropped)."""
    sq = ((pred_xy - truth) ** 2).sum(-1)
    return (2.0 * torch.log(sigma) + sq / (2.0 * sigma * sigma)).mean()
