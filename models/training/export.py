"""Exports a trained checkpoint to two ONNX graphs, verifies and times them.

    python -m models.training.export --checkpoint runs/2d/checkpoint.pt \\
        --name rrtformer2d --out models/

Writes to ``--out``:

* ``<name>.encoder.onnx`` — ``occupancy [B, 1, H, W]`` (or ``[B, 1, Z, Y, X]``)
  float32, 1 = blocked → ``features [B, C, h, w]`` (``[B, C, d, h, w]``).
* ``<name>.sampler.onnx`` — ``features``, ``tokens [B, L, D]``,
  ``mask [B, L]`` (float32, 1 = real, left-aligned), ``start [B, D]``,
  ``goal [B, D]`` → ``logits [B, K]``, ``means [B, K, T, D]`` (offsets of the
  next T = ``horizon`` nodes from the last real token, one trajectory per
  component), ``log_stds [B, K, T, D]``. B and L are dynamic.
* ``golden_<name>.json`` — a small fixed input and the PyTorch outputs, for a
  Rust test to reproduce to 1e-4.
* ``manifest.json`` — this model's entry merged in (files + sha256, shapes,
  normalisation, parameter count, validation loss, training time).

Verification runs ONNX Runtime against PyTorch on random inputs (max abs
diff) and measures per-call latency with one intra-op thread.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np
import onnxruntime as ort
import torch
from torch.export import Dim

from .rrtformer_model import ModelConfig, RRTformer, count_parameters


def sha256(p: Path) -> str:
    h = hashlib.sha256()
    with open(p, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def session(path: Path) -> ort.InferenceSession:
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    so.inter_op_num_threads = 1
    so.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
    return ort.InferenceSession(str(path), so, providers=["CPUExecutionProvider"])


def median_ms(fn, warmup: int = 5, reps: int = 50) -> float:
    for _ in range(warmup):
        fn()
    ts = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        ts.append((time.perf_counter() - t) * 1e3)
    return statistics.median(ts)


GUIDE_CLIP = 4.0  # src/learned/guide.rs


def cost_to_go(occ: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """The guide channel of `src/learned/guide.rs` (Dijkstra over the 3^D − 1
    neighbourhood, no corner cutting, from the goal's cell; distance ÷ the
    largest size, clipped at GUIDE_CLIP; blocked and unreachable cells hold
    it). ``occ`` has array axes ([y, x] / [z, y, x]); ``goal`` is normalised,
    x first. Used for the golden file only: training reads datagen's
    guides.npy, written by the Rust function itself."""
    import heapq
    import itertools

    shape = occ.shape
    dim = len(shape)
    size_xfirst = shape[::-1]
    src = tuple(min(max(int(np.floor(goal[a] * size_xfirst[a])), 0), size_xfirst[a] - 1) for a in range(dim))[::-1]
    free = occ < 0.5
    dist = np.full(shape, np.inf)
    dist[src] = 0.0
    heap = [(0.0, src)]
    offsets = [o for o in itertools.product((-1, 0, 1), repeat=dim) if any(o)]
    while heap:
        d, c = heapq.heappop(heap)
        if d > dist[c]:
            continue
        for o in offsets:
            n = tuple(ci + oi for ci, oi in zip(c, o))
            if any(v < 0 or v >= shape[a] for a, v in enumerate(n)) or not free[n]:
                continue
            nz = [a for a in range(dim) if o[a]]
            if len(nz) > 1:
                ok = True
                for k in range(1, (1 << len(nz)) - 1):
                    m = list(c)
                    for j, a in enumerate(nz):
                        if k >> j & 1:
                            m[a] += o[a]
                    ok &= bool(free[tuple(m)])
                if not ok:
                    continue
            nd = d + float(np.sqrt(len(nz)))
            if nd < dist[n]:
                dist[n] = nd
                heapq.heappush(heap, (nd, n))
    out = np.minimum(dist / max(shape), GUIDE_CLIP).astype(np.float32)
    out[(~free) & (np.arange(occ.size).reshape(shape) != np.ravel_multi_index(src, shape))] = GUIDE_CLIP
    out[~np.isfinite(dist)] = GUIDE_CLIP
    return out


def random_map(rng: np.random.Generator, b: int, dim: int, size: int, guided: bool = False) -> np.ndarray:
    m = np.zeros((b, 2 if guided else 1) + (size,) * dim, np.float32)
    for i in range(b):
        for _ in range(8):
            lo = rng.integers(0, size - 4, dim)
            ext = rng.integers(3, size // 4, dim)
            m[(i, 0) + tuple(slice(l, l + e) for l, e in zip(lo, ext))] = 1.0
        if guided:
            m[i, 1] = rng.uniform(0.0, GUIDE_CLIP, (size,) * dim)
    return m


def random_sampler_inputs(rng: np.random.Generator, b: int, l: int, dim: int) -> dict[str, np.ndarray]:
    tokens = rng.random((b, l, dim)).astype(np.float32)
    n = rng.integers(1, l + 1, b)
    n[0] = l  # at least one full row, one single-node row
    n[-1] = 1
    mask = (np.arange(l)[None, :] < n[:, None]).astype(np.float32)
    tokens *= mask[..., None]
    return {"tokens": tokens, "mask": mask, "start": rng.random((b, dim)).astype(np.float32), "goal": rng.random((b, dim)).astype(np.float32)}


def golden_inputs(cfg: ModelConfig) -> tuple[np.ndarray, list[int], dict[str, np.ndarray]]:
    """Deterministic, easy to rebuild in Rust: one central box, two queries."""
    s, d = cfg.model_size, cfg.dim
    occ = np.zeros((1, 2 if cfg.guided else 1) + (s,) * d, np.float32)
    lo, hi = int(0.4 * s), int(0.6 * s)
    occ[(0, 0) + (slice(lo, hi),) * d] = 1.0  # same box in every axis
    blocked = np.flatnonzero(occ[0, 0].reshape(-1)).tolist()
    if cfg.guided:  # towards the golden queries' goal
        occ[0, 1] = cost_to_go(occ[0, 0], np.full(d, 0.9))
    L = 4
    pts = np.array([[0.1 + 0.05 * i] * d for i in range(L)], np.float32)
    tokens = np.zeros((2, L, d), np.float32)
    mask = np.zeros((2, L), np.float32)
    tokens[0], mask[0] = pts, 1.0
    tokens[1, :1], mask[1, :1] = pts[:1], 1.0
    start = np.tile(pts[:1], (2, 1))
    goal = np.full((2, d), 0.9, np.float32)
    return occ, blocked, {"tokens": tokens, "mask": mask, "start": start, "goal": goal}


def _git_commit() -> str:
    """The repository commit the model was exported from (`-dirty` if modified)."""
    import subprocess

    try:
        rev = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True).stdout.strip()
        return rev + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument("--name", required=True, help="model name, e.g. rrtformer2d")
    ap.add_argument("--out", required=True, help="output folder (models/ for release, /tmp for smoke tests)")
    ap.add_argument("--opset", type=int, default=20, help="≥ 18; 3D GridSample needs 20")
    ap.add_argument("--training-log", default=None, help="default: training_log.json next to the checkpoint")
    a = ap.parse_args()

    torch.set_num_threads(1)
    ckpt = torch.load(a.checkpoint, map_location="cpu", weights_only=False)
    cfg = ModelConfig.from_dict(ckpt["config"])
    model = RRTformer(cfg)
    model.load_state_dict(ckpt["state_dict"])
    model.eval()
    d, s = cfg.dim, cfg.model_size
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    enc_path, smp_path = out / f"{a.name}.encoder.onnx", out / f"{a.name}.sampler.onnx"
    rng = np.random.default_rng(0)

    # --- export -----------------------------------------------------------
    occ_ex = torch.from_numpy(random_map(rng, 2, d, s, cfg.guided))
    B, L = Dim("batch", min=1, max=4096), Dim("seq", min=1, max=256)
    torch.onnx.export(
        model.encoder, (occ_ex,), str(enc_path), dynamo=True, opset_version=a.opset,
        input_names=["occupancy"], output_names=["features"],
        dynamic_shapes={"occupancy": {0: B}}, external_data=False,
    )
    with torch.no_grad():
        feats_ex = model.encoder(occ_ex)
    si = {k: torch.from_numpy(v) for k, v in random_sampler_inputs(rng, 2, 8, d).items()}
    torch.onnx.export(
        model.sampler, (feats_ex, si["tokens"], si["mask"], si["start"], si["goal"]), str(smp_path),
        dynamo=True, opset_version=a.opset,
        input_names=["features", "tokens", "mask", "start", "goal"], output_names=["logits", "means", "log_stds"],
        dynamic_shapes={"features": {0: B}, "tokens": {0: B, 1: L}, "mask": {0: B, 1: L}, "start": {0: B}, "goal": {0: B}},
        external_data=False,
    )

    # --- verify -----------------------------------------------------------
    enc, smp = session(enc_path), session(smp_path)
    diffs: dict[str, float] = {}
    for b, l in ((1, 1), (3, 8), (5, 16), (2, 40)):
        occ = random_map(rng, b, d, s, cfg.guided)
        si = random_sampler_inputs(rng, b, l, d)
        with torch.no_grad():
            f_pt = model.encoder(torch.from_numpy(occ))
            o_pt = model.sampler(f_pt, *(torch.from_numpy(si[k]) for k in ("tokens", "mask", "start", "goal")))
        f_ox = enc.run(None, {"occupancy": occ})[0]
        o_ox = smp.run(None, {"features": f_pt.numpy(), **si})
        diffs["features"] = max(diffs.get("features", 0.0), float(np.abs(f_ox - f_pt.numpy()).max()))
        for name, x, y in zip(("logits", "means", "log_stds"), o_ox, o_pt):
            diffs[name] = max(diffs.get(name, 0.0), float(np.abs(x - y.numpy()).max()))
    print("max abs diff ONNX Runtime vs PyTorch:", json.dumps(diffs))
    if max(diffs.values()) > 1e-3:
        raise SystemExit("ONNX outputs disagree with PyTorch")

    # --- latency (1 intra-op thread) ---------------------------------------
    occ1 = random_map(rng, 1, d, s, cfg.guided)
    f1 = enc.run(None, {"occupancy": occ1})[0]
    lat = {"encoder_b1_ms": median_ms(lambda: enc.run(None, {"occupancy": occ1}), reps=30)}
    for l in (8, 16):
        si = random_sampler_inputs(rng, 1, l, d)
        feed = {"features": f1, **si}
        lat[f"sampler_b1_L{l}_ms"] = median_ms(lambda: smp.run(None, feed), reps=200)
    si = random_sampler_inputs(rng, 16, 16, d)
    feed16 = {"features": np.repeat(f1, 16, axis=0), **si}
    lat["sampler_b16_L16_ms"] = median_ms(lambda: smp.run(None, feed16), reps=50)
    lat = {k: round(v, 4) for k, v in lat.items()}
    print("latency (median, 1 thread):", json.dumps(lat))

    # --- golden -----------------------------------------------------------
    g_occ, blocked, g_in = golden_inputs(cfg)
    with torch.no_grad():
        g_f = model.encoder(torch.from_numpy(g_occ))
        g_feats = np.repeat(g_f.numpy(), 2, axis=0)
        g_out = model.sampler(torch.from_numpy(g_feats), *(torch.from_numpy(g_in[k]) for k in ("tokens", "mask", "start", "goal")))
    fl = g_f.numpy().reshape(-1)
    golden = {
        "name": a.name,
        "tolerance": 1e-4,
        "occupancy": {"shape": list(g_occ.shape), "blocked_flat_indices": blocked,
                      "note": "row-major over the spatial dims ([y, x] or [z, y, x]); 1.0 at these, 0.0 elsewhere"},
        **({"guide": {"goal": [0.9] * d, "values": g_occ[0, 1].reshape(-1).tolist(),
                      "note": "channel 1: the cost-to-go guide towards `goal` (src/learned/guide.rs)"}} if cfg.guided else {}),
        "features": {"shape": list(g_f.shape), "first_32": fl[:32].tolist(), "sum": float(fl.astype(np.float64).sum()),
                     "abs_sum": float(np.abs(fl).astype(np.float64).sum())},
        "sampler_inputs": {k: v.tolist() for k, v in g_in.items()},
        "sampler_inputs_note": "features = the encoder output above, repeated along the batch dim",
        "outputs": {k: v.numpy().tolist() for k, v in zip(("logits", "means", "log_stds"), g_out)},
    }
    (out / f"golden_{a.name}.json").write_text(json.dumps(golden))
    ox = smp.run(None, {"features": g_feats, **g_in})
    print("golden ONNX vs PyTorch max abs diff:", max(float(np.abs(x - y.numpy()).max()) for x, y in zip(ox, g_out)))

    # --- manifest -----------------------------------------------------------
    log_path = Path(a.training_log) if a.training_log else Path(a.checkpoint).with_name("training_log.json")
    tlog: dict[str, Any] = json.loads(log_path.read_text()) if log_path.exists() else {}
    fshape = list(g_f.shape[1:])
    spatial = ["H", "W"] if d == 2 else ["Z", "Y", "X"]
    entry = {
        "dim": d,
        "model_size": s,
        "files": {
            "encoder": {"path": enc_path.name, "sha256": sha256(enc_path)},
            "sampler": {"path": smp_path.name, "sha256": sha256(smp_path)},
            "golden": {"path": f"golden_{a.name}.json", "sha256": sha256(out / f"golden_{a.name}.json")},
        },
        "opset": a.opset,
        "encoder": {
            "inputs": {"occupancy": {"dtype": "float32", "shape": ["B", 2 if cfg.guided else 1] + [s] * d,
                                     "axes": ["B", "C"] + spatial,
                                     "channels": ["occupancy", "cost_to_go_guide"] if cfg.guided else ["occupancy"]}},
            "outputs": {"features": {"dtype": "float32", "shape": ["B"] + fshape}},
        },
        "sampler": {
            "inputs": {
                "features": {"dtype": "float32", "shape": ["B"] + fshape},
                "tokens": {"dtype": "float32", "shape": ["B", "L", d]},
                "mask": {"dtype": "float32", "shape": ["B", "L"], "meaning": "1 = real node, 0 = padding; real nodes left-aligned, oldest first, at least one"},
                "start": {"dtype": "float32", "shape": ["B", d]},
                "goal": {"dtype": "float32", "shape": ["B", d]},
            },
            "outputs": {
                "logits": {"dtype": "float32", "shape": ["B", cfg.n_components]},
                "means": {
                    "dtype": "float32",
                    "shape": ["B", cfg.n_components, cfg.horizon, d],
                    "meaning": "offsets of the next `horizon` nodes from the last real token (one trajectory per component)",
                },
                "log_stds": {"dtype": "float32", "shape": ["B", cfg.n_components, cfg.horizon, d]},
            },
            "max_nodes_trained": cfg.max_nodes,
            "horizon": cfg.horizon,
            "region_grid": cfg.region_grid,
        },
        "normalisation": {
            "coords": "cell coordinate / model_size, x first; cell i spans [i, i+1) so its centre is (i+0.5)/model_size",
            "occupancy": "1.0 = blocked, 0.0 = free, array axes [y, x] (2D) / [z, y, x] (3D), y up; resample real maps to model_size",
            "step": cfg.step,
        },
        "config": cfg.to_dict(),
        "parameters": {"total": count_parameters(model), "encoder": count_parameters(model.encoder), "sampler": count_parameters(model.sampler)},
        "validation_nll": float(ckpt.get("val", {}).get("nll", float("nan"))),
        "validation_mode_err_cells": float(ckpt.get("val", {}).get("mode_err_cells", float("nan"))),
        "training_time_s": tlog.get("wall_time_s"),
        "training_steps": tlog.get("steps"),
        "data_meta": tlog.get("data_meta"),
        "verification_max_abs_diff": diffs,
        "latency_ms_1thread": lat,
        "exported_with": {"torch": torch.__version__, "onnxruntime": ort.__version__},
        "commit": _git_commit(),
        "map_resolution_handling": (
            "any grid size and aspect ratio: the whole grid maps onto [0,1]^D per axis "
            "(u = (world - origin) / (cells * resolution)), occupancy resampled to model_size "
            "conservatively (a model cell is blocked iff any source cell it overlaps is); "
            "samples map back the same way"
        ),
    }
    man_path = out / "manifest.json"
    manifest = json.loads(man_path.read_text()) if man_path.exists() else {"format_version": 1, "models": {}}
    manifest.setdefault("models", {})[a.name] = entry
    man_path.write_text(json.dumps(manifest, indent=2) + "\n")
    print(f"wrote {enc_path}, {smp_path}, golden_{a.name}.json, manifest entry '{a.name}' in {man_path}")


if __name__ == "__main__":
    main()
