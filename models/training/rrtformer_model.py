"""RRT*former sampler model (2D and 3D), as trained here and exported to ONNX.

Two parts, exported as two ONNX graphs so the service can cache the first:

* :class:`MapEncoder` — a small strided CNN over the occupancy map.
  ``[B, 1, H, W]`` (2D) or ``[B, 1, Z, Y, X]`` (3D) float32, 1 = blocked →
  features ``[B, C, h, w]`` / ``[B, C, d, h, w]``. It downsamples early
  (100×100 → 25×25, 50³ → 13³) so it runs once per map version in a few
  milliseconds; the service caches its output by map content hash.
* :class:`NodeSampler` — a small Transformer encoder over
  ``[start token, goal token, last L nodes of the branch]`` that predicts a
  K-component mixture of *trajectories*: each component is the next
  ``horizon`` nodes, as diagonal Gaussians over their offsets from the last
  real node (``horizon = 1`` is the paper's single next node). One call
  then serves ``horizon`` planner samples. With ``region_grid = r > 0`` the
  node tokens also attend to ``r^D`` region tokens (the map features
  average-pooled on an ``r^D`` grid, with their centres' positions): a
  bird's-eye view of the whole map, so the next nodes can head for a gap or
  a door that is far from every node's own receptive field.

Conventions (shared with the Rust side; see ``README.md``):

* Coordinates are normalised: cell coordinate ÷ model size, x first
  (``(x, y)`` or ``(x, y, z)``). The map covers ``[0, 1]^D``; cell ``i``
  spans ``[i/S, (i+1)/S)`` so its centre is ``(i + 0.5)/S``.
* Map tensors are ``[n, y, x]`` (2D) / ``[n, z, y, x]`` (3D): width = x,
  height = y, depth = z. ``grid_sample`` takes its last grid axis in the
  order (x, y[, z]) = (width, height[, depth]), so normalised coords map to the
  grid by ``g = 2·u − 1`` with *no* axis swap; ``align_corners=False`` treats
  ``-1``/``+1`` as the outer edges of the map, matching the convention above.
* Token mask: float32 ``[B, L]``, 1.0 = real node, 0.0 = padding. Real nodes
  are left-aligned (slots ``0..n-1``, oldest first, newest at ``n-1``) and
  ``n >= 1``. The readout is at slot ``n-1`` (the last real token), never the
  last slot.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import torch
import torch.nn.functional as F
from torch import Tensor, nn


@dataclass
class ModelConfig:
    """Hyper-parameters; stored in the checkpoint and the manifest."""

    dim: int = 2
    model_size: int = 100
    feat_channels: int = 32
    enc_channels: tuple[int, ...] = (16, 32)
    # Kernel of the encoder's last (stride-1) conv: 3, or 1 for a cheap
    # pointwise projection (the 3D model: the 3³ conv at 13³ was 3/4 of the
    # encoder's cost).
    enc_last_kernel: int = 3
    # Kernel of the first (stride-2) conv; 0 = the default (5 in 2D, 3 in
    # 3D). 2 makes it a non-overlapping patch embedding (the cheap 3D
    # encoder).
    enc_first_kernel: int = 0
    d_model: int = 64
    n_layers: int = 3
    n_heads: int = 4
    d_ff: int = 128
    n_components: int = 6
    max_nodes: int = 16
    fourier_freqs: int = 8
    # Typical distance between consecutive path nodes in normalised units
    # (4 cells / model size). Means and stds are predicted in units of this.
    step: float = 0.04
    dropout: float = 0.0
    # Future nodes predicted per call (1 = the paper's next node only).
    horizon: int = 1
    # Region tokens per axis (0 = none); must divide the feature grid.
    region_grid: int = 0
    # A second encoder channel: the cost-to-go guide (the geodesic distance
    # to the goal on the model grid, `src/learned/guide.rs`, datagen's
    # guides.npy). The encoder input is then [B, 2, ...].
    guided: bool = False
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["enc_channels"] = list(self.enc_channels)
        return d

    @staticmethod
    def from_dict(d: dict[str, Any]) -> "ModelConfig":
        d = dict(d)
        d["enc_channels"] = tuple(d.get("enc_channels", (16, 32)))
        return ModelConfig(**d)

    @staticmethod
    def default_for(dim: int, model_size: int | None = None) -> "ModelConfig":
        if dim == 2:
            return ModelConfig(dim=2, model_size=model_size or 100, step=4.0 / (model_size or 100))
        if dim == 3:
            return ModelConfig(
                dim=3,
                model_size=model_size or 50,
                # Patch embedding 2³/2 → 3³/2 → pointwise: 0.45 ms at 50³
                # on one thread, against 2.1 ms for 3³/2 → 3³/2 → 3³.
                enc_channels=(4, 16),
                enc_first_kernel=2,
                enc_last_kernel=1,
                feat_channels=32,
                step=4.0 / (model_size or 50),
            )
        raise ValueError(f"dim must be 2 or 3, got {dim}")


class MapEncoder(nn.Module):
    """Strided CNN: two stride-2 convs (÷4 resolution) then one 3×3 conv.

    100×100 → 50 → 25; 50³ → 25 → 13 (kernel 3, padding 1, stride 2).
    """

    def __init__(self, cfg: ModelConfig) -> None:
        super().__init__()
        conv = nn.Conv2d if cfg.dim == 2 else nn.Conv3d
        c1, c2 = cfg.enc_channels
        k1 = cfg.enc_first_kernel or (5 if cfg.dim == 2 else 3)
        self.net = nn.Sequential(
            conv(2 if cfg.guided else 1, c1, kernel_size=k1, stride=2, padding=(k1 - 1) // 2),
            nn.ReLU(),
            conv(c1, c2, kernel_size=3, stride=2, padding=1),
            nn.ReLU(),
            conv(c2, cfg.feat_channels, kernel_size=cfg.enc_last_kernel, stride=1, padding=cfg.enc_last_kernel // 2),
        )

    def forward(self, occupancy: Tensor) -> Tensor:
        # Centre the input (free = -0.5, blocked = +0.5) so zero padding at
        # the border reads as "half blocked" rather than "free". The guide
        # channel (0 at the goal … 4 = blocked/unreachable) is shifted alike.
        return self.net(occupancy - 0.5)


def fourier_features(coords: Tensor, n_freqs: int) -> Tensor:
    """Sinusoidal encoding of coordinates in [0, 1]: [..., D] → [..., D·2·F].

    This is the paper's sin/cos positional encoding of (x, y) positions, with
    octave frequencies π·2^k so it resolves both the map scale and the cell.
    """
    freqs = math.pi * (2.0 ** torch.arange(n_freqs, dtype=coords.dtype, device=coords.device))
    ang = coords.unsqueeze(-1) * freqs  # [..., D, F]
    return torch.cat([torch.sin(ang), torch.cos(ang)], dim=-1).flatten(-2)


def order_encoding(n_slots: int, d_model: int, device: torch.device) -> Tensor:
    """Standard 1-D sinusoidal table [n_slots, d_model] (index = age of node)."""
    pos = torch.arange(n_slots, dtype=torch.float32, device=device).unsqueeze(1)
    div = torch.exp(torch.arange(0, d_model, 2, dtype=torch.float32, device=device) * (-math.log(10000.0) / d_model))
    pe = torch.zeros(n_slots, d_model, device=device)
    pe[:, 0::2] = torch.sin(pos * div)
    pe[:, 1::2] = torch.cos(pos * div)
    return pe


class EncoderLayer(nn.Module):
    """Pre-LN Transformer encoder layer written out with plain ops.

    ``nn.TransformerEncoderLayer``'s inference fast path (nested tensors,
    fused kernels) is avoided so that the exported graph is exactly the
    trained math and the mask is an explicit additive bias.
    """

    def __init__(self, d_model: int, n_heads: int, d_ff: int, dropout: float) -> None:
        super().__init__()
        self.n_heads = n_heads
        self.d_head = d_model // n_heads
        self.ln1 = nn.LayerNorm(d_model)
        self.qkv = nn.Linear(d_model, 3 * d_model)
        self.proj = nn.Linear(d_model, d_model)
        self.ln2 = nn.LayerNorm(d_model)
        self.ff = nn.Sequential(nn.Linear(d_model, d_ff), nn.GELU(), nn.Linear(d_ff, d_model))
        self.drop = nn.Dropout(dropout)

    def forward(self, x: Tensor, attn_bias: Tensor, memory: Tensor | None = None) -> Tensor:
        """``memory [B, M, d]`` (region tokens) is attended to as extra keys and
        values but not updated: its projections are the only per-call cost."""
        b, s, d = x.shape
        h = self.ln1(x)
        qkv = self.qkv(h).reshape(b, s, 3, self.n_heads, self.d_head).permute(2, 0, 3, 1, 4)
        q, k, v = qkv[0], qkv[1], qkv[2]
        if memory is not None:
            # Keys and values only (no queries: memory is not updated).
            m = memory.shape[1]
            w, bias = self.qkv.weight[d:], self.qkv.bias[d:]
            kv = F.linear(self.ln1(memory), w, bias).reshape(b, m, 2, self.n_heads, self.d_head).permute(2, 0, 3, 1, 4)
            k, v = torch.cat([k, kv[0]], dim=2), torch.cat([v, kv[1]], dim=2)
        att = (q @ k.transpose(-1, -2)) * (1.0 / math.sqrt(self.d_head)) + attn_bias  # [B, h, S, T]
        att = torch.softmax(att, dim=-1)
        y = (att @ v).transpose(1, 2).reshape(b, s, d)
        x = x + self.drop(self.proj(y))
        return x + self.drop(self.ff(self.ln2(x)))


class NodeSampler(nn.Module):
    """Transformer over [start, goal, nodes...] → Gaussian mixture over the next offset."""

    def __init__(self, cfg: ModelConfig) -> None:
        super().__init__()
        self.cfg = cfg
        d, dm = cfg.dim, cfg.d_model
        ff_in = d * 2 * cfg.fourier_freqs
        self.coord_in = nn.Linear(d + ff_in, dm)
        self.feat_in = nn.Linear(cfg.feat_channels, dm)
        self.type_emb = nn.Parameter(torch.zeros(4, dm))  # 0 start, 1 goal, 2 node, 3 region
        nn.init.normal_(self.type_emb, std=0.02)
        self.register_buffer("order_pe", order_encoding(cfg.max_nodes * 4, dm, torch.device("cpu")), persistent=False)
        self.layers = nn.ModuleList(EncoderLayer(dm, cfg.n_heads, cfg.d_ff, cfg.dropout) for _ in range(cfg.n_layers))
        self.ln_out = nn.LayerNorm(dm)
        k, t = cfg.n_components, cfg.horizon
        # Readout also sees (goal − last) and (last − start) in step units.
        self.head = nn.Sequential(nn.Linear(dm + 2 * d, dm), nn.GELU(), nn.Linear(dm, k * (1 + 2 * t * d)))
        self.log_step = math.log(cfg.step)
        # Waypoint t's spread bound grows like sqrt(t) (a random walk's).
        self.register_buffer(
            "log_horizon", 0.5 * torch.log(torch.arange(1, t + 1, dtype=torch.float32)).reshape(1, 1, t, 1), persistent=False
        )
        if cfg.region_grid > 0:
            r = cfg.region_grid
            centres = (torch.arange(r, dtype=torch.float32) + 0.5) / r
            # Row-major over the pooled grid ([y, x] / [z, y, x]): x fastest,
            # as the pooled features flatten.
            if d == 3:
                zz, yy, xx = torch.meshgrid(centres, centres, centres, indexing="ij")
                pos = torch.stack([xx.reshape(-1), yy.reshape(-1), zz.reshape(-1)], dim=-1)
            else:
                yy, xx = torch.meshgrid(centres, centres, indexing="ij")
                pos = torch.stack([xx.reshape(-1), yy.reshape(-1)], dim=-1)
            self.register_buffer("region_pos", pos, persistent=False)  # [r^D, D], (x, y[, z])

    def regions(self, features: Tensor) -> Tensor:
        """Region tokens ``[B, r^D, dm]``: pooled features + their centres' positions."""
        r = self.cfg.region_grid
        size = features.shape[-1]
        if size % r != 0:
            raise ValueError(f"region_grid {r} does not divide the feature grid {size}")
        pool = F.avg_pool2d if self.cfg.dim == 2 else F.avg_pool3d
        pooled = pool(features, kernel_size=size // r).flatten(2).transpose(1, 2)  # [B, r^D, C], x fastest
        pos = torch.cat([self.region_pos, fourier_features(self.region_pos, self.cfg.fourier_freqs)], dim=-1)
        return self.feat_in(pooled) + self.coord_in(pos).unsqueeze(0) + self.type_emb[3]

    def gather(self, features: Tensor, coords: Tensor) -> Tensor:
        """Bilinear/trilinear map features at normalised coords: [B, N, D] → [B, N, C]."""
        grid = coords * 2.0 - 1.0  # [0,1] → [-1,1]; last axis stays (x, y[, z])
        if self.cfg.dim == 2:
            out = F.grid_sample(features, grid.unsqueeze(1), mode="bilinear", padding_mode="border", align_corners=False)
            return out.squeeze(2).transpose(1, 2)  # [B, C, 1, N] → [B, N, C]
        out = F.grid_sample(
            features, grid.unsqueeze(1).unsqueeze(1), mode="bilinear", padding_mode="border", align_corners=False
        )
        return out.flatten(2).transpose(1, 2)  # [B, C, 1, 1, N] → [B, N, C]

    def embed(self, features: Tensor, coords: Tensor) -> Tensor:
        pos = torch.cat([coords, fourier_features(coords, self.cfg.fourier_freqs)], dim=-1)
        return self.coord_in(pos) + self.feat_in(self.gather(features, coords))

    def forward(
        self, features: Tensor, tokens: Tensor, mask: Tensor, start: Tensor, goal: Tensor
    ) -> tuple[Tensor, Tensor, Tensor]:
        """Returns ``(logits [B,K], means [B,K,T,D], log_stds [B,K,T,D])``.

        ``means[:, k, t]`` is the offset of the ``t+1``-th next node from the
        last real node in normalised units:
        ``node_t = last + means[k, t] + exp(log_stds[k, t]) * eps``.
        """
        b, l, d = tokens.shape
        k, hz = self.cfg.n_components, self.cfg.horizon
        mask = mask.to(tokens.dtype)
        n_real = mask.sum(dim=1, keepdim=True)  # [B, 1]
        # Age of each slot: 0 for the newest real node, 1 for the one before...
        slot = torch.arange(l, device=tokens.device, dtype=tokens.dtype).unsqueeze(0)
        age = (n_real - 1.0 - slot).clamp(min=0.0, max=float(self.order_pe.shape[0] - 1)).long()
        order = self.order_pe[age]  # [B, L, dm]

        sg = torch.stack([start, goal], dim=1)  # [B, 2, D]
        all_coords = torch.cat([sg, tokens], dim=1)  # [B, 2+L, D]
        x = self.embed(features, all_coords)
        type_ids = torch.cat([self.type_emb[0:2].unsqueeze(0).expand(b, 2, -1), self.type_emb[2].expand(b, l, -1) + order], dim=1)
        x = x + type_ids

        valid = torch.cat([torch.ones(b, 2, dtype=mask.dtype, device=mask.device), mask], dim=1)  # [B, S]
        memory = None
        if self.cfg.region_grid > 0:
            memory = self.regions(features)
            valid = torch.cat([valid, torch.ones(b, memory.shape[1], dtype=mask.dtype, device=mask.device)], dim=1)
        attn_bias = ((1.0 - valid) * -1e9).unsqueeze(1).unsqueeze(1)  # [B, 1, 1, S (+ M)]
        for layer in self.layers:
            x = layer(x, attn_bias, memory)
        x = self.ln_out(x)

        last_idx = (n_real - 1.0).clamp(min=0.0).long() + 2  # [B, 1] in sequence coords
        h = torch.gather(x, 1, last_idx.unsqueeze(-1).expand(b, 1, x.shape[-1])).squeeze(1)  # [B, dm]
        last = torch.gather(tokens, 1, (last_idx - 2).unsqueeze(-1).expand(b, 1, d)).squeeze(1)  # [B, D]
        inv_step = 1.0 / self.cfg.step
        rel = torch.cat([(goal - last) * inv_step, (last - start) * inv_step], dim=-1)
        rel = torch.clamp(rel, -30.0, 30.0) / 10.0
        out = self.head(torch.cat([h, rel], dim=-1))
        logits = out[:, :k]
        # Per-waypoint increments (each about one step), summed along the
        # trajectory: waypoint t's mean is the offset from the last node.
        steps = out[:, k : k + k * hz * d].reshape(b, k, hz, d) * self.cfg.step
        means = torch.cumsum(steps, dim=2)
        raw_ls = out[:, k + k * hz * d :].reshape(b, k, hz, d)
        # Soft-bounded to step·sqrt(t)·[e^-4, e^2]; avoids collapse on
        # near-duplicate targets.
        log_stds = self.log_step + self.log_horizon - 1.0 + 3.0 * torch.tanh(raw_ls / 3.0)
        return logits, means, log_stds


class RRTformer(nn.Module):
    """Encoder + sampler; ``forward`` runs one example per map row."""

    def __init__(self, cfg: ModelConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.encoder = MapEncoder(cfg)
        self.sampler = NodeSampler(cfg)

    def forward(
        self, maps: Tensor, map_index: Tensor, tokens: Tensor, mask: Tensor, start: Tensor, goal: Tensor
    ) -> tuple[Tensor, Tensor, Tensor]:
        """``maps`` has one row per distinct map in the batch (encoder runs once
        per map); ``map_index[b]`` picks the map of example ``b``."""
        feats = self.encoder(maps)
        return self.sampler(feats.index_select(0, map_index), tokens, mask, start, goal)


def mixture_nll(logits: Tensor, means: Tensor, log_stds: Tensor, target_offset: Tensor) -> Tensor:
    """Per-example negative log-likelihood of the trajectory ``target_offset
    [B, T, D]`` (offsets of the next T nodes from the last node) under the
    trajectory mixture, divided by T (a per-node figure, comparable across
    horizons)."""
    log_w = torch.log_softmax(logits, dim=-1)  # [B, K]
    z = (target_offset.unsqueeze(1) - means) * torch.exp(-log_stds)  # [B, K, T, D]
    per_node = -0.5 * (z * z).sum(-1) - log_stds.sum(-1) - 0.5 * means.shape[-1] * math.log(2.0 * math.pi)
    log_n = per_node.sum(-1)  # [B, K]
    return -torch.logsumexp(log_w + log_n, dim=-1) / means.shape[2]


def count_parameters(module: nn.Module) -> int:
    return sum(p.numel() for p in module.parameters())
