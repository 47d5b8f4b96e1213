"""A checkpoint for ``train.py --init`` from a shipped model, with a longer horizon.

Reads the exported graphs of ``--name`` (their weights, by the PyTorch
names; see ``compact.weights_from_exported``) into an ``RRTformer`` of the
same configuration but ``--horizon`` future nodes per call. Everything but
the head's output layer is copied; that layer's rows for waypoint ``t`` are
the shipped model's rows for its one next node (the same logits, every
increment the predicted step: a constant-velocity trajectory whose spread
grows like √t through the model's own bound), so the new model starts out
predicting exactly what the shipped one does for the next node, and the
checkpoint's first waypoint is checked against the shipped graph::

    python -m models.training.warm_start --models models --name rrtformer2d --horizon 8 \\
        --out runs/2d-h8-init/checkpoint.pt
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
import torch
from onnx import numpy_helper

from .compact import random_feed, weights_from_exported
from .rrtformer_model import ModelConfig, RRTformer


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--models", type=Path, default=Path("models"))
    ap.add_argument("--name", required=True)
    ap.add_argument("--horizon", type=int, required=True)
    ap.add_argument("--out", type=Path, required=True)
    a = ap.parse_args()

    entry = json.loads((a.models / "manifest.json").read_text())["models"][a.name]
    files = entry["files"]
    shipped = ModelConfig.from_dict(entry["config"])
    if shipped.horizon != 1:
        raise SystemExit("the shipped model already predicts trajectories")
    cfg = ModelConfig.from_dict(entry["config"])
    cfg.horizon = a.horizon
    model = RRTformer(cfg)
    state = model.state_dict()

    smp_path = a.models / files.get("sampler_exported", files["sampler"])["path"]
    enc_path = a.models / files.get("encoder_exported", files["encoder"])["path"]
    w = weights_from_exported(onnx.load(str(smp_path)), entry["config"])
    new = {}
    for k, v in w.items():
        if k == "order_pe":
            continue
        if k == "type_emb":
            v = np.concatenate([v[:3], state["sampler.type_emb"][3:].numpy()], axis=0)
        new[f"sampler.{k}"] = torch.from_numpy(np.array(v, dtype=np.float32, copy=True))
    for t in onnx.load(str(enc_path)).graph.initializer:
        if t.name.startswith("net."):
            new[f"encoder.{t.name}"] = torch.from_numpy(numpy_helper.to_array(t).copy())

    # Output layer: [logits K | increments K·T·D | raw spreads K·T·D].
    k, d, hz = cfg.n_components, cfg.dim, cfg.horizon
    w2, b2 = new.pop("sampler.head.2.weight"), new.pop("sampler.head.2.bias")
    rows = list(range(k))
    for block in (k, k + k * d):  # the one-node increments, then spreads
        rows += [block + kk * d + dd for kk in range(k) for _ in range(hz) for dd in range(d)]
    new["sampler.head.2.weight"] = w2[rows].clone()
    new["sampler.head.2.bias"] = b2[rows].clone()
    missing = set(state) - set(new)
    if missing:
        raise SystemExit(f"no weights for {sorted(missing)}")
    model.load_state_dict(new, strict=True)
    model.eval()

    # The first waypoint must be the shipped model's next node.
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    ref = ort.InferenceSession(str(smp_path), so, providers=["CPUExecutionProvider"])
    rng = np.random.default_rng(0)
    worst = 0.0
    for l in (1, 4, cfg.max_nodes):
        feed = random_feed(rng, entry["config"], 2, l, [l, max(1, l // 2)])
        lg, mu, ls = ref.run(None, feed)
        with torch.no_grad():
            t = {n: torch.from_numpy(v) for n, v in feed.items()}
            lg2, mu2, ls2 = model.sampler(t["features"], t["tokens"], t["mask"], t["start"], t["goal"])
        worst = max(
            worst,
            float(np.abs(lg - lg2.numpy()).max()),
            float(np.abs(mu[:, :, 0] - mu2.numpy()[:, :, 0]).max()),
            float(np.abs(ls[:, :, 0] - ls2.numpy()[:, :, 0]).max()),
        )
    print(f"first waypoint against the shipped graph: max abs diff {worst:.2e}")
    if worst > 1e-4:
        raise SystemExit("the warm start does not reproduce the shipped model")
    a.out.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"config": cfg.to_dict(), "state_dict": model.state_dict(), "epoch": 0, "val": {}}, a.out)
    print(f"wrote {a.out} (horizon {hz}, from {a.name})")


if __name__ == "__main__":
    main()
