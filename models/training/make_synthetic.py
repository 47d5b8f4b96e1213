"""Tiny synthetic dataset in the `rrtformer datagen` format, for smoke tests.

Random axis-aligned boxes; start and goal on free cells; the "path" is the
straight segment start → goal resampled at the datagen step (4 cells). Paths
are not collision-free or optimal: this only exercises the pipeline
(train → export → ONNX Runtime verification), it is not training data.

    python -m models.training.make_synthetic --dim 2 --scenes 300 --out /tmp/syn2d
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


def make(dim: int, scenes: int, size: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    shape = (size,) * dim
    maps = np.zeros((scenes,) + shape, np.uint8)
    starts = np.empty((scenes, dim), np.float32)
    goals = np.empty((scenes, dim), np.float32)
    paths: list[np.ndarray] = []
    step = 4.0 / size
    for n in range(scenes):
        for _ in range(rng.integers(4, 12)):
            lo = rng.integers(0, size - 4, dim)
            ext = rng.integers(3, size // 4, dim)
            sl = tuple(slice(l, min(size, l + e)) for l, e in zip(lo, ext))
            maps[n][sl[::-1]] = 1  # array axes are reversed coords: [y, x] / [z, y, x]
        free = np.argwhere(maps[n] == 0)[:, ::-1]  # → (x, y[, z])
        while True:
            a, b = free[rng.integers(len(free), size=2)]
            if np.linalg.norm(a - b) > size / 3:
                break
        s, g = (a + 0.5) / size, (b + 0.5) / size
        k = int(np.ceil(np.linalg.norm(g - s) / step))
        t = np.linspace(0.0, 1.0, k + 1)[:, None]
        paths.append((s + t * (g - s)).astype(np.float32))
        starts[n], goals[n] = s, g
    offsets = np.zeros(scenes + 1, np.int64)
    offsets[1:] = np.cumsum([len(p) for p in paths])
    return dict(maps=maps, starts=starts, goals=goals, nodes=np.concatenate(paths), offsets=offsets)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dim", type=int, choices=(2, 3), default=2)
    ap.add_argument("--scenes", type=int, default=300)
    ap.add_argument("--size", type=int, default=None, help="model size (default 100 in 2D, 50 in 3D)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    size = a.size or (100 if a.dim == 2 else 50)
    arrays = make(a.dim, a.scenes, size, a.seed)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    for name, arr in arrays.items():
        np.save(out / f"{name}.npy", arr)
    meta = {"format_version": 1, "dim": a.dim, "model_size": size, "count": a.scenes, "generator": "make_synthetic.py", "seed": a.seed}
    (out / "meta.json").write_text(json.dumps(meta, indent=2))
    print(f"wrote {a.scenes} scenes, {len(arrays['nodes'])} nodes to {out}")


if __name__ == "__main__":
    main()
