"""Reads `rrtformer datagen` output and builds map-grouped training batches.

Directory layout (format_version 1)::

    maps.npy     uint8  [N, H, W] or [N, Z, Y, X]   1 = blocked
    starts.npy   float32 [N, D]  normalised, x first
    goals.npy    float32 [N, D]
    nodes.npy    float32 [M, D]  resampled optimal paths, concatenated
    offsets.npy  int64   [N+1]   path n = nodes[offsets[n]:offsets[n+1]]
    meta.json    {"format_version": 1, "dim", "model_size", "count", ...}
    guides.npy   float32 [N, H, W] (optional, `datagen --guide`): the cost-to-go
                 guide towards each scene's goal, a guided model's second channel

Example (n, k) for k in 1..K of path p0..pK: map n, start, goal, prefix
p0..p(k-1) (its last L nodes, left-aligned, masked) → target offsets
p(k+t) − p(k-1) for t in 0..T-1 (the next T nodes; past the goal, the goal
again: a trajectory that has arrived stays there).
This branch-prefix sequence is exactly what the planner feeds at inference
(the root-to-node branch being extended), avoiding the reference code's
train/inference mismatch.

Batches group examples by map: a batch holds a few maps and all (or up to
``max_per_map``) of their examples, so the encoder runs once per map per batch.
The train/validation split is by map, never by example.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np


@dataclass
class Batch:
    maps: np.ndarray  # float32 [G, C, *spatial] (C = 2 with the guide channel)
    map_index: np.ndarray  # int64 [B] into maps
    tokens: np.ndarray  # float32 [B, L, D]
    mask: np.ndarray  # float32 [B, L]
    start: np.ndarray  # float32 [B, D]
    goal: np.ndarray  # float32 [B, D]
    target: np.ndarray  # float32 [B, T, D] offsets of the next T nodes from the last real token


class PathDataset:
    """Memory-mapped view over one datagen directory."""

    def __init__(self, root: str | Path, use_guides: bool = True) -> None:
        self.root = Path(root)
        self.meta: dict = json.loads((self.root / "meta.json").read_text())
        if self.meta.get("format_version") != 1:
            raise ValueError(f"unsupported format_version {self.meta.get('format_version')!r}")
        self.dim: int = int(self.meta["dim"])
        size = self.meta["model_size"]
        # datagen writes one size per axis ([100, 100]); the model is cubic.
        sizes = [int(v) for v in size] if isinstance(size, list) else [int(size)]
        if len(set(sizes)) != 1:
            raise ValueError(f"non-cubic model_size {size} is not supported")
        self.model_size: int = sizes[0]
        load = lambda name: np.load(self.root / name, mmap_mode="r")  # noqa: E731
        self.maps = load("maps.npy")
        self.starts = load("starts.npy")
        self.goals = load("goals.npy")
        self.nodes = load("nodes.npy")
        self.offsets = np.asarray(load("offsets.npy"), dtype=np.int64)
        self.guides = load("guides.npy") if use_guides and (self.root / "guides.npy").exists() else None
        if self.guides is not None and self.guides.shape != self.maps.shape:
            raise ValueError(f"guides.npy has shape {self.guides.shape}, maps.npy {self.maps.shape}")
        n = self.maps.shape[0]
        if self.maps.ndim != self.dim + 1:
            raise ValueError(f"maps.npy has shape {self.maps.shape}, expected {self.dim} spatial dims")
        if self.offsets.shape[0] != n + 1 or self.starts.shape != (n, self.dim) or self.goals.shape != (n, self.dim):
            raise ValueError("inconsistent array shapes in dataset")
        if self.nodes.shape[1] != self.dim or self.offsets[-1] != self.nodes.shape[0]:
            raise ValueError("nodes.npy / offsets.npy disagree")
        # Number of examples per map = path length − 1 (≥ 0).
        self.examples_per_map = np.maximum(np.diff(self.offsets) - 1, 0)

    def __len__(self) -> int:
        return int(self.maps.shape[0])

    def split(self, val_fraction: float = 0.05, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Map indices (train, val), split by map with a fixed seed."""
        usable = np.flatnonzero(self.examples_per_map > 0)
        rng = np.random.default_rng(seed)
        perm = rng.permutation(usable)
        n_val = max(1, int(round(len(perm) * val_fraction))) if len(perm) > 1 else 0
        return np.sort(perm[n_val:]), np.sort(perm[:n_val])

    def n_examples(self, map_ids: np.ndarray) -> int:
        return int(self.examples_per_map[map_ids].sum())

    def batches(
        self,
        map_ids: np.ndarray,
        batch_size: int,
        seq_len: int,
        rng: np.random.Generator | None,
        max_per_map: int = 64,
        prefix_noise: float = 0.0,
        horizon: int = 1,
    ) -> Iterator[Batch]:
        """Yields map-grouped batches; ``rng=None`` → fixed order, all examples.

        ``prefix_noise`` (normalised units, training only): half of the
        examples get Gaussian noise of that σ on every prefix token, and the
        target stays the true next node (so the offset is measured from the
        noisy last token). At inference the model continues its own, slightly
        off, rollouts; trained only on exact optimal prefixes it learns to
        extrapolate straight lines and ignores the map (exposure bias). With
        the noise it must read the map and the goal to steer back.
        """
        order = rng.permutation(map_ids) if rng is not None else np.asarray(map_ids)
        d, L = self.dim, seq_len
        pending: list[tuple[int, np.ndarray]] = []
        count = 0
        for m in order:
            m = int(m)
            ks = np.arange(1, self.examples_per_map[m] + 1)
            if rng is not None and len(ks) > max_per_map:
                ks = np.sort(rng.choice(ks, max_per_map, replace=False))
            pending.append((m, ks))
            count += len(ks)
            if count >= batch_size:
                yield self._assemble(pending, L, d, rng, prefix_noise, horizon)
                pending, count = [], 0
        if pending:
            yield self._assemble(pending, L, d, rng, prefix_noise, horizon)

    def _assemble(
        self,
        pending: list[tuple[int, np.ndarray]],
        L: int,
        d: int,
        rng: np.random.Generator | None = None,
        prefix_noise: float = 0.0,
        horizon: int = 1,
    ) -> Batch:
        total = sum(len(ks) for _, ks in pending)
        tokens = np.zeros((total, L, d), np.float32)
        mask = np.zeros((total, L), np.float32)
        start = np.empty((total, d), np.float32)
        goal = np.empty((total, d), np.float32)
        target = np.empty((total, horizon, d), np.float32)
        map_index = np.empty(total, np.int64)
        channels = 1 if self.guides is None else 2
        maps = np.empty((len(pending), channels) + self.maps.shape[1:], np.float32)
        row = 0
        for g, (m, ks) in enumerate(pending):
            maps[g, 0] = self.maps[m]
            if self.guides is not None:
                maps[g, 1] = self.guides[m]
            path = np.asarray(self.nodes[self.offsets[m] : self.offsets[m + 1]], dtype=np.float32)
            s, gl = np.asarray(self.starts[m]), np.asarray(self.goals[m])
            for k in ks:
                lo = max(0, k - L)
                n = k - lo
                tokens[row, :n] = path[lo:k]
                if rng is not None and prefix_noise > 0.0 and rng.random() < 0.5:
                    tokens[row, :n] += rng.normal(0.0, prefix_noise, (n, d)).astype(np.float32)
                mask[row, :n] = 1.0
                future = np.minimum(np.arange(k, k + horizon), len(path) - 1)
                target[row] = path[future] - tokens[row, n - 1]
                start[row], goal[row], map_index[row] = s, gl, g
                row += 1
        return Batch(maps, map_index, tokens, mask, start, goal, target)
