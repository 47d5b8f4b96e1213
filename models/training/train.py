"""Trains the RRT*former sampler on `rrtformer datagen` output.

    python -m models.training.train --data data/2d --dim 2 --out runs/2d \\
        --epochs 20 --batch 256 --max-minutes 80

Adam, lr 1e-3 with cosine decay over the run. The schedule's progress is the
larger of (step / planned steps) and (elapsed / time budget), so a run that
hits ``--max-minutes`` still ends at the low learning rate. Loss is the
trajectory-mixture negative log-likelihood of the next ``--horizon`` nodes'
offsets (normalised units, per node). Per epoch it logs train and validation
NLL plus the validation error of the most probable component's first and last
waypoint, in cells. Writes ``checkpoint.pt`` (best
validation NLL), ``training_log.json`` and ``training_log.csv`` to ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import time
from pathlib import Path

import numpy as np
import torch

from .dataset import Batch, PathDataset
from .rrtformer_model import ModelConfig, RRTformer, count_parameters, mixture_nll


def to_torch(b: Batch) -> dict[str, torch.Tensor]:
    return {k: torch.from_numpy(np.ascontiguousarray(getattr(b, k))) for k in b.__dataclass_fields__}


def augment(b: Batch, rng: np.random.Generator, dim: int) -> Batch:
    """Random flips (and, in 2D, an x↔y transpose), applied to maps and coords alike."""
    maps, coords = b.maps, [b.tokens, b.start, b.goal]
    target = b.target.copy()
    coords = [c.copy() for c in coords]
    for axis in range(dim):  # coord axis `axis` ↔ array axis -(axis+1)
        if rng.random() < 0.5:
            maps = np.flip(maps, axis=-(axis + 1))
            for c in coords:
                c[..., axis] = 1.0 - c[..., axis]
            target[..., axis] = -target[..., axis]
    if dim == 2 and rng.random() < 0.5:
        maps = np.swapaxes(maps, -1, -2)
        coords = [c[..., ::-1].copy() for c in coords]
        target = target[..., ::-1].copy()
    tokens, start, goal = coords
    tokens = tokens * b.mask[..., None]  # keep padding at exactly zero
    return Batch(np.ascontiguousarray(maps), b.map_index, tokens, b.mask, start, goal, target)


def evaluate(model: RRTformer, ds: PathDataset, ids: np.ndarray, batch: int, seq_len: int, max_batches: int) -> dict[str, float]:
    model.eval()
    tot, err, err_last, n = 0.0, 0.0, 0.0, 0
    with torch.no_grad():
        for i, b in enumerate(ds.batches(ids, batch, seq_len, rng=None, horizon=model.cfg.horizon)):
            if i >= max_batches:
                break
            t = to_torch(b)
            logits, means, log_stds = model(t["maps"], t["map_index"], t["tokens"], t["mask"], t["start"], t["goal"])
            tot += float(mixture_nll(logits, means, log_stds, t["target"]).sum())
            best = means[torch.arange(means.shape[0]), logits.argmax(-1)]  # [B, T, D]
            e = (best - t["target"]).norm(dim=-1) * ds.model_size  # [B, T]
            err += float(e[:, 0].sum())
            err_last += float(e[:, -1].sum())
            n += t["target"].shape[0]
    model.train()
    return {"nll": tot / max(n, 1), "mode_err_cells": err / max(n, 1), "mode_err_last_cells": err_last / max(n, 1), "examples": n}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True)
    ap.add_argument("--dim", type=int, choices=(2, 3), required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--epochs", type=int, default=20)
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--max-minutes", type=float, default=80.0)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--seq-len", type=int, default=16, help="last L prefix nodes fed to the model")
    ap.add_argument("--d-model", type=int, default=64)
    ap.add_argument("--layers", type=int, default=3)
    ap.add_argument("--heads", type=int, default=4)
    ap.add_argument("--components", type=int, default=6)
    ap.add_argument("--horizon", type=int, default=1, help="future nodes predicted per call")
    ap.add_argument("--region-grid", type=int, default=0, help="region tokens per axis (0 = none; must divide the feature grid)")
    ap.add_argument("--val-fraction", type=float, default=0.05)
    ap.add_argument("--val-batches", type=int, default=50, help="cap on validation batches per epoch")
    ap.add_argument("--no-augment", action="store_true")
    ap.add_argument("--no-guide", action="store_true", help="ignore the dataset's guides.npy (an unguided model)")
    ap.add_argument(
        "--prefix-noise-cells",
        type=float,
        default=1.0,
        help="σ (cells at the model size) of the noise on half of the training prefixes; 0 = exact prefixes",
    )
    ap.add_argument("--threads", type=int, default=0, help="torch intra-op threads (0 = default)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--init", default=None, help="start from this checkpoint's weights (same config; a fresh schedule)")
    a = ap.parse_args()

    if a.threads:
        torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    rng = np.random.default_rng(a.seed)
    ds = PathDataset(a.data, use_guides=not a.no_guide)
    if ds.dim != a.dim:
        raise SystemExit(f"--dim {a.dim} but dataset has dim {ds.dim}")
    train_ids, val_ids = ds.split(a.val_fraction, a.seed)
    cfg = ModelConfig.default_for(a.dim, ds.model_size)
    cfg.d_model, cfg.n_layers, cfg.n_heads, cfg.n_components = a.d_model, a.layers, a.heads, a.components
    cfg.d_ff, cfg.max_nodes = 2 * a.d_model, a.seq_len
    cfg.horizon, cfg.region_grid = a.horizon, a.region_grid
    cfg.guided = ds.guides is not None
    model = RRTformer(cfg)
    if a.init:
        init = torch.load(a.init, map_location="cpu", weights_only=False)
        if ModelConfig.from_dict(init["config"]) != cfg:
            raise SystemExit(f"--init {a.init} was trained with another config")
        model.load_state_dict(init["state_dict"])
    opt = torch.optim.Adam(model.parameters(), lr=a.lr)
    n_train = ds.n_examples(train_ids)
    steps_per_epoch = max(1, math.ceil(n_train / a.batch))
    planned = steps_per_epoch * a.epochs
    budget_s = a.max_minutes * 60.0
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    print(
        f"maps train/val {len(train_ids)}/{len(val_ids)}, examples {n_train}/{ds.n_examples(val_ids)}, "
        f"params {count_parameters(model)} (encoder {count_parameters(model.encoder)}), {planned} planned steps"
    )

    t0 = time.monotonic()
    step, history, best_val, stop = 0, [], math.inf, False
    for epoch in range(a.epochs):
        ep_loss, ep_n = 0.0, 0
        for b in ds.batches(
            train_ids, a.batch, a.seq_len, rng, prefix_noise=a.prefix_noise_cells / cfg.model_size, horizon=cfg.horizon
        ):
            elapsed = time.monotonic() - t0
            progress = min(1.0, max(step / planned, elapsed / budget_s))
            if elapsed >= budget_s:
                stop = True
                break
            for g in opt.param_groups:
                g["lr"] = a.lr * (0.02 + 0.98 * 0.5 * (1.0 + math.cos(math.pi * progress)))
            if not a.no_augment:
                b = augment(b, rng, a.dim)
            t = to_torch(b)
            logits, means, log_stds = model(t["maps"], t["map_index"], t["tokens"], t["mask"], t["start"], t["goal"])
            loss = mixture_nll(logits, means, log_stds, t["target"]).mean()
            opt.zero_grad(set_to_none=True)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
            opt.step()
            step += 1
            ep_loss += loss.item() * t["target"].shape[0]
            ep_n += t["target"].shape[0]
        if ep_n == 0:
            break
        val = evaluate(model, ds, val_ids, a.batch, a.seq_len, a.val_batches)
        rec = {
            "epoch": epoch + 1,
            "step": step,
            "wall_s": round(time.monotonic() - t0, 2),
            "lr": opt.param_groups[0]["lr"],
            "train_nll": ep_loss / ep_n,
            "val_nll": val["nll"],
            "val_mode_err_cells": val["mode_err_cells"],
            "val_mode_err_last_cells": val["mode_err_last_cells"],
            "partial_epoch": stop,
        }
        history.append(rec)
        print(json.dumps(rec))
        if val["nll"] < best_val:
            best_val = val["nll"]
            torch.save({"config": cfg.to_dict(), "state_dict": model.state_dict(), "epoch": epoch + 1, "val": val}, out / "checkpoint.pt")
        if stop:
            break

    wall = time.monotonic() - t0
    log = {
        "config": cfg.to_dict(),
        "args": vars(a),
        "parameters": {"total": count_parameters(model), "encoder": count_parameters(model.encoder), "sampler": count_parameters(model.sampler)},
        "maps": {"train": int(len(train_ids)), "val": int(len(val_ids))},
        "examples": {"train": n_train, "val": ds.n_examples(val_ids)},
        "steps": step,
        "wall_time_s": round(wall, 2),
        "stopped_by_time_budget": stop,
        "best_val_nll": best_val,
        "history": history,
        "data_meta": ds.meta,
        "torch": torch.__version__,
    }
    (out / "training_log.json").write_text(json.dumps(log, indent=2))
    if history:
        with open(out / "training_log.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(history[0]))
            w.writeheader()
            w.writerows(history)
    print(f"done: {step} steps in {wall:.1f} s, best val NLL {best_val:.4f} → {out / 'checkpoint.pt'}")


if __name__ == "__main__":
    main()
