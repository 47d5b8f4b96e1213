"""Closed-loop check of an exported 2D model: greedy rollouts on held-out maps, per family.

Teacher-forced validation loss says how well the model predicts the next
nodes of an *optimal* prefix; a planner feeds it its own, slightly-off,
prefixes. This script rolls the model out on its own predictions (most
likely component, no planner, no collision checks) from the start of up to
``--maps`` scenes per family of a dataset and reports, per family, how many
reach the goal, how many predicted segments cross an obstacle, the rollout
length against the dataset's optimal path, and the model calls it took.
A trajectory model (horizon T > 1) follows all T waypoints of each call.
A guided model (encoder input with two channels) reads the dataset's
``guides.npy`` (``rrtformer datagen --guide``) as its second channel.

Use a dataset of seeds the model never saw, e.g.::

    rrtformer datagen --dim 2 --scenes 600 --first-seed 5000000 --guide --out data/2d-heldout
    python -m models.training.rollout_check --models models --data data/2d-heldout --maps 40
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np
import onnxruntime as ort


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", required=True, help="folder with rrtformer2d.{encoder,sampler}.onnx")
    ap.add_argument("--data", required=True, help="rrtformer datagen --dim 2 output")
    ap.add_argument("--maps", type=int, default=40, help="scenes per family")
    ap.add_argument("--max-steps", type=int, default=80, help="waypoints per rollout")
    ap.add_argument("--seq-len", type=int, default=8, help="last L nodes fed to the model")
    a = ap.parse_args()
    m_dir, d_dir = Path(a.models), Path(a.data)
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    enc = ort.InferenceSession(str(m_dir / "rrtformer2d.encoder.onnx"), opts)
    smp = ort.InferenceSession(str(m_dir / "rrtformer2d.sampler.onnx"), opts)
    maps = np.load(d_dir / "maps.npy", mmap_mode="r")
    guided = enc.get_inputs()[0].shape[1] == 2
    guides = np.load(d_dir / "guides.npy", mmap_mode="r") if guided else None
    nodes = np.load(d_dir / "nodes.npy")
    offsets = np.load(d_dir / "offsets.npy")
    families = np.load(d_dir / "families.npy")
    meta = json.loads((d_dir / "meta.json").read_text())
    names = meta.get("family_codes", {"0": "paper2d", "1": "variety2d"})
    size = maps.shape[-1]
    step = 4.0 / size

    def blocked(m: np.ndarray, q: np.ndarray) -> bool:
        x, y = int(q[0] * size), int(q[1] * size)
        return not (0 <= x < size and 0 <= y < size) or bool(m[y, x])

    by_family: dict[int, list[int]] = defaultdict(list)
    for i in range(len(families)):
        if len(by_family[int(families[i])]) < a.maps:
            by_family[int(families[i])].append(i)

    rows = []
    for code in sorted(by_family):
        reached, crossings, ratios, calls = 0, 0, [], []
        for n in by_family[code]:
            m = np.asarray(maps[n])
            path = nodes[offsets[n] : offsets[n + 1]]
            start, goal = path[0], path[-1]
            inp = m[None, None].astype(np.float32)
            if guides is not None:
                inp = np.concatenate([inp, np.asarray(guides[n], np.float32)[None, None]], axis=1)
            feats = enc.run(None, {"occupancy": inp})[0]
            toks, n_calls, done = [start.copy()], 0, False
            while len(toks) <= a.max_steps and not done:
                t = np.array([toks[-a.seq_len :]], np.float32)
                logits, means, _ = smp.run(
                    None,
                    {
                        "features": feats,
                        "tokens": t,
                        "mask": np.ones((1, t.shape[1]), np.float32),
                        "start": start[None].astype(np.float32),
                        "goal": goal[None].astype(np.float32),
                    },
                )
                n_calls += 1
                traj = means[0][int(logits[0].argmax())]  # [T, D] or [D]
                traj = traj.reshape(-1, 2)
                anchor = toks[-1]
                for off in traj:
                    nxt = anchor + off
                    prev = toks[-1]
                    if any(blocked(m, prev + (nxt - prev) * f) for f in np.linspace(0, 1, 10)):
                        crossings += 1
                    toks.append(nxt)
                    if np.linalg.norm(nxt - goal) < step:
                        reached += 1
                        done = True
                        break
            length = sum(np.linalg.norm(p - q) for p, q in zip(toks[:-1], toks[1:]))
            optimal = sum(np.linalg.norm(p - q) for p, q in zip(path[:-1], path[1:]))
            ratios.append(length / max(optimal, 1e-9))
            calls.append(n_calls)
        k = len(by_family[code])
        rows.append((names.get(str(code), str(code)), k, reached, crossings, float(np.median(ratios)), float(np.mean(calls))))
    print("| family | maps | reached the goal | segments through obstacles | rollout length / optimal (median) | model calls per rollout (mean) |")
    print("|---|---|---|---|---|---|")
    for name, k, reached, crossings, ratio, calls in rows:
        print(f"| {name} | {k} | {reached}/{k} | {crossings} | {ratio:.3f} | {calls:.1f} |")


if __name__ == "__main__":
    main()
