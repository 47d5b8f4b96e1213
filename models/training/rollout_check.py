"""Closed-loop check of an exported 2D model: greedy rollouts on held-out maps.

Teacher-forced validation loss says how well the model predicts the next node
of an *optimal* prefix; a planner feeds it its own, slightly-off, prefixes.
This script rolls the model out on its own predictions (most likely
component, no planner, no collision checks) from the start of each of the
last ``--maps`` paper2d scenes of a dataset (the validation end of the seed
range) and reports how many reach the goal, how many predicted segments cross
an obstacle, and the rollout length against the dataset's optimal path.

    python -m models.training.rollout_check --models models --data data/2d --maps 40
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import onnxruntime as ort


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", required=True, help="folder with rrtformer2d.{encoder,sampler}.onnx")
    ap.add_argument("--data", required=True, help="rrtformer datagen --dim 2 output")
    ap.add_argument("--maps", type=int, default=40)
    ap.add_argument("--max-steps", type=int, default=60)
    a = ap.parse_args()
    m_dir, d_dir = Path(a.models), Path(a.data)
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    enc = ort.InferenceSession(str(m_dir / "rrtformer2d.encoder.onnx"), opts)
    smp = ort.InferenceSession(str(m_dir / "rrtformer2d.sampler.onnx"), opts)
    maps = np.load(d_dir / "maps.npy", mmap_mode="r")
    nodes = np.load(d_dir / "nodes.npy")
    offsets = np.load(d_dir / "offsets.npy")
    families = np.load(d_dir / "families.npy")
    size = maps.shape[-1]
    step = 4.0 / size
    picked = [i for i in range(len(families) - 1, -1, -1) if families[i] == 0][: a.maps]

    def blocked(m: np.ndarray, q: np.ndarray) -> bool:
        x, y = int(q[0] * size), int(q[1] * size)
        return not (0 <= x < size and 0 <= y < size) or bool(m[y, x])

    reached, crossings, ratios = 0, 0, []
    for n in picked:
        m = np.asarray(maps[n])
        path = nodes[offsets[n] : offsets[n + 1]]
        start, goal = path[0], path[-1]
        feats = enc.run(None, {"occupancy": m[None, None].astype(np.float32)})[0]
        toks = [start.copy()]
        for _ in range(a.max_steps):
            t = np.array([toks[-16:]], np.float32)
            out = smp.run(
                None,
                {
                    "features": feats,
                    "tokens": t,
                    "mask": np.ones((1, t.shape[1]), np.float32),
                    "start": start[None].astype(np.float32),
                    "goal": goal[None].astype(np.float32),
                },
            )
            logits, means = out[0], out[1]
            nxt = toks[-1] + means[0][int(logits[0].argmax())]
            if any(blocked(m, toks[-1] + (nxt - toks[-1]) * f) for f in np.linspace(0, 1, 10)):
                crossings += 1
            toks.append(nxt)
            if np.linalg.norm(nxt - goal) < step:
                reached += 1
                break
        length = sum(np.linalg.norm(p - q) for p, q in zip(toks[:-1], toks[1:]))
        optimal = sum(np.linalg.norm(p - q) for p, q in zip(path[:-1], path[1:]))
        ratios.append(length / optimal)
    print(
        f"greedy rollouts on {len(picked)} paper2d maps: reached the goal {reached}/{len(picked)}, "
        f"{crossings} predicted segments cross an obstacle, rollout length / optimal median {np.median(ratios):.3f}"
    )


if __name__ == "__main__":
    main()
