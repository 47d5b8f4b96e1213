"""The sampler graph the service runs: the same math in fewer than half the nodes.

``torch.onnx.export`` writes the sampler Transformer op by op: every reshape,
permute, mask and bias of ``rrtformer_model.NodeSampler`` is a node of its
own (168 in 2D). At batch 1 and a branch of at most 16 nodes the
arithmetic is a few hundred thousand multiply-adds, so much of a call is
ONNX Runtime's fixed cost per node (measured here: a bare ``run`` ~7 µs, a
10 × 64 · 64 MatMul ~1.5 µs) rather than the work.

This tool rebuilds the *same function* from the trained weights with fused
ONNX Runtime operators (``com.microsoft`` ``Attention``,
``SkipLayerNormalization``, ``BiasGelu``, all in the standard CPU build) and
with every constant folded into the weights:

* the Fourier features are one ``MatMul`` by the frequencies and a ``Sin`` and a
  ``Cos`` (the input projection's rows are reordered to match);
* the coordinate and map-feature projections are one ``MatMul`` of their
  concatenated inputs; both biases, the token-type and the age embeddings
  are one table looked up by the reverse cumulative sum of the mask (the age
  of a real node plus one);
* each pre-LN encoder layer is ``Attention`` (QKV projection, masked softmax
  attention), ``MatMul``, ``SkipLayerNormalization`` (residual + LN),
  ``MatMul``, ``BiasGelu``, ``MatMul``; the next layer's first LN and the
  final LN are fused with the residual the same way;
* the readout's scaling of ``(goal − last, last − start)`` by the step and
  ``1/10``, the step scale and the cumulative sum over the horizon of the
  means, and the ``1/3`` inside the ``tanh`` of the spreads are folded into
  the head's weights.

Inputs, outputs, shapes (batch and branch length dynamic) and semantics are
those of the exported graph, which stays in ``models/`` as the reference;
``main`` checks the two against each other on random branches (padding
included) and writes ``<name>.sampler.compact.onnx`` with its manifest entry
(``files.sampler`` points at it, ``files.sampler_exported`` at the reference).
It needs ``onnx``, ``numpy`` and ``onnxruntime`` only, no PyTorch::

    python models/training/compact.py --models models --name rrtformer2d

Where it is exact (no padding read by the first convolution: the 3D
encoder), the encoder's input centring is folded into that convolution's
bias as well (``<name>.encoder.compact.onnx``, ``files.encoder_exported``).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import time
from pathlib import Path

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

F32 = np.float32


def order_encoding(n_slots: int, d_model: int) -> np.ndarray:
    """``rrtformer_model.order_encoding`` in numpy (float32 as there)."""
    pos = np.arange(n_slots, dtype=F32)[:, None]
    div = np.exp(np.arange(0, d_model, 2, dtype=F32) * F32(-math.log(10000.0) / d_model))
    pe = np.zeros((n_slots, d_model), dtype=F32)
    pe[:, 0::2] = np.sin(pos * div)
    pe[:, 1::2] = np.cos(pos * div)
    return pe


def weights_from_exported(model: onnx.ModelProto, cfg: dict) -> dict[str, np.ndarray]:
    """The sampler's trained parameters, by their PyTorch names, read back from
    a graph written by ``export.py``.

    Named initializers keep their state-dict names there; the transposed
    projection matrices are anonymous and are taken by role: the ``MatMul``
    weights in graph order are ``coord_in``, ``feat_in`` (told apart by their
    input size), then per layer ``qkv``, ``proj``, ``ff.0``, ``ff.2``. The
    caller verifies the rebuilt graph against this one, which catches a wrong
    assignment.
    """
    init = {t.name: numpy_helper.to_array(t) for t in model.graph.initializer}
    d, dm, n_layers, c = cfg["dim"], cfg["d_model"], cfg["n_layers"], cfg["feat_channels"]
    pos_in = d + 2 * d * cfg["fourier_freqs"]
    w = {k: v for k, v in init.items() if "." in k}
    matmul_w = [
        init[n.input[1]]
        for n in model.graph.node
        if n.op_type == "MatMul" and n.input[1] in init and "." not in n.input[1]
    ]
    embed = [m for m in matmul_w if m.shape in {(pos_in, dm), (c, dm)}]
    layer_w = [m for m in matmul_w if m.shape not in {(pos_in, dm), (c, dm)}]
    (coord,) = [m for m in embed if m.shape == (pos_in, dm)] if pos_in != c else [embed[0]]
    (feat,) = [m for m in embed if m.shape == (c, dm)] if pos_in != c else [embed[1]]
    w["coord_in.weight"], w["feat_in.weight"] = coord.T, feat.T
    expected = [(dm, 3 * dm), (dm, dm), (dm, cfg["d_ff"]), (cfg["d_ff"], dm)] * n_layers
    if [m.shape for m in layer_w] != expected:
        raise ValueError(f"unexpected MatMul weights {[m.shape for m in layer_w]}; expected {expected}")
    for i in range(n_layers):
        qkv, proj, ff0, ff2 = layer_w[4 * i : 4 * i + 4]
        w[f"layers.{i}.qkv.weight"] = qkv.T
        w[f"layers.{i}.proj.weight"] = proj.T
        w[f"layers.{i}.ff.0.weight"] = ff0.T
        w[f"layers.{i}.ff.2.weight"] = ff2.T
    (t01,) = [v for k, v in init.items() if "." not in k and v.shape == (1, 2, dm)]
    (t2,) = [v for k, v in init.items() if "." not in k and v.shape == (dm,)]
    w["type_emb"] = np.concatenate([t01[0], t2[None], np.zeros((1, dm), F32)], axis=0)
    n_slots = 4 * cfg["max_nodes"]
    pe = order_encoding(n_slots, dm)
    # The graph's own age table bit for bit where it has one (sin/cos of
    # large arguments differ in the last ulp); with d_model = 4 · max_nodes
    # the projection matrices have its shape too, hence the comparison.
    stored = [
        v for k, v in init.items() if "." not in k and v.shape == (n_slots, dm) and np.allclose(v, pe, atol=1e-5)
    ]
    w["order_pe"] = stored[0] if stored else pe
    return w


class _Graph:
    """A small builder: named constants and nodes, in order."""

    def __init__(self) -> None:
        self.nodes: list[onnx.NodeProto] = []
        self.inits: list[onnx.TensorProto] = []
        self._n = 0

    def const(self, name: str, value: np.ndarray) -> str:
        self.inits.append(numpy_helper.from_array(np.asarray(value), name))
        return name

    def op(self, op_type: str, inputs: list[str], n_out: int = 1, domain: str = "", **attrs) -> list[str]:
        self._n += 1
        outs = [f"{op_type.lower()}_{self._n}_{i}" for i in range(n_out)]
        self.nodes.append(helper.make_node(op_type, inputs, outs, name=f"{op_type}_{self._n}", domain=domain, **attrs))
        return outs

    def one(self, op_type: str, inputs: list[str], domain: str = "", **attrs) -> str:
        return self.op(op_type, inputs, 1, domain, **attrs)[0]


def build_compact_sampler(w: dict[str, np.ndarray], cfg: dict, opset: int = 20) -> onnx.ModelProto:
    """The sampler graph of ``NodeSampler.forward`` (``region_grid`` 0) from its
    parameters ``w`` (PyTorch names, plus ``order_pe`` and ``type_emb`` as a
    ``[4, d_model]`` table)."""
    if cfg.get("region_grid", 0):
        raise ValueError("region tokens (region_grid > 0) are not supported by the compact graph")
    d, dm, heads = cfg["dim"], cfg["d_model"], cfg["n_heads"]
    n_f, k, hz, c = cfg["fourier_freqs"], cfg["n_components"], cfg["horizon"], cfg["feat_channels"]
    step, n_layers = float(cfg["step"]), cfg["n_layers"]
    eps = 1e-5
    g = _Graph()

    # --- token coordinates: [start, goal, tokens...] -------------------------
    sg_axes = g.const("axes_1", np.array([1], np.int64))
    s1 = g.one("Unsqueeze", ["start", sg_axes])
    g1 = g.one("Unsqueeze", ["goal", sg_axes])
    coords = g.one("Concat", [s1, g1, "tokens"], axis=1)  # [B, S, D]

    # Fourier features: angle[d·F + f] = coord_d · π 2^f.
    freqs = math.pi * (2.0 ** np.arange(n_f, dtype=F32))
    wf = np.zeros((d, d * n_f), F32)
    for i in range(d):
        wf[i, i * n_f : (i + 1) * n_f] = freqs
    ang = g.one("MatMul", [coords, g.const("fourier_freqs", wf)])
    sin = g.one("Sin", [ang])
    cos = g.one("Cos", [ang])

    # Map features at the tokens (bilinear / trilinear, border, as trained).
    grid = g.one("Sub", [g.one("Mul", [coords, g.const("two", np.array(2.0, F32))]), g.const("one", np.array(1.0, F32))])
    grid_axes = g.const("grid_axes", np.array([1] if d == 2 else [1, 2], np.int64))
    sampled = g.one(
        "GridSample",
        ["features", g.one("Unsqueeze", [grid, grid_axes])],
        align_corners=0,
        mode="linear",
        padding_mode="border",
    )  # [B, C, 1, (1,) S]
    feat = g.one("Transpose", [g.one("Reshape", [sampled, g.const("bcs", np.array([0, c, -1], np.int64))])], perm=[0, 2, 1])

    # One projection of [coords, sin, cos, features]: coord_in's rows are
    # [coords, (sin f.., cos f..) per axis]; here sin of every axis, then cos.
    wc = w["coord_in.weight"].T  # [D + 2DF, dm]
    sin_rows = [d + i * 2 * n_f + f for i in range(d) for f in range(n_f)]
    cos_rows = [d + i * 2 * n_f + n_f + f for i in range(d) for f in range(n_f)]
    w_emb = np.concatenate([wc[:d], wc[sin_rows], wc[cos_rows], w["feat_in.weight"].T], axis=0)
    emb_in = g.one("Concat", [coords, sin, cos, feat], axis=-1)
    x_emb = g.one("MatMul", [emb_in, g.const("w_embed", w_emb.astype(F32))])  # [B, S, dm]

    # Type and age embeddings (+ both projection biases). A real node's age is
    # n_real − 1 − slot; the reverse cumulative sum of the left-aligned mask
    # is n_real − slot there (so age + 1) and 0 on padding, whose age the
    # exported graph clamps to 0 as well.
    bias = w["coord_in.bias"] + w["feat_in.bias"]
    te, pe = w["type_emb"], w["order_pe"]
    n_slots = pe.shape[0]
    tok_table = te[2] + np.concatenate([pe[:1], pe], axis=0) + bias  # row r = age r − 1 (row 0: padding)
    sg_table = (te[:2] + bias)[None]  # [1, 2, dm]
    rc = g.one("CumSum", ["mask", g.const("axis_1", np.array(1, np.int64))], reverse=1)
    rc = g.one("Clip", [rc, g.const("zero", np.array(0.0, F32)), g.const("max_age", np.array(float(n_slots), F32))])
    tok_type = g.one("Gather", [g.const("token_table", tok_table.astype(F32)), g.one("Cast", [rc], to=TensorProto.INT64)])
    n_tok = g.one("Shape", ["mask"], start=1, end=2)
    x_sg, x_tok = g.op("Split", [x_emb, g.one("Concat", [g.const("two_i", np.array([2], np.int64)), n_tok], axis=0)], 2, axis=1)
    x = g.one(
        "Concat",
        [g.one("Add", [x_sg, g.const("sg_table", sg_table.astype(F32))]), g.one("Add", [x_tok, tok_type])],
        axis=1,
    )

    # Attention mask: start and goal always, then the mask.
    valid = g.one(
        "Pad",
        ["mask", g.const("pad_sg", np.array([0, 2, 0, 0], np.int64)), g.const("one_pad", np.array(1.0, F32))],
        mode="constant",
    )
    valid = g.one("Cast", [valid], to=TensorProto.INT32)

    # --- encoder layers -------------------------------------------------------
    h = g.one("LayerNormalization", [x, g.const("l0_ln1_w", w["layers.0.ln1.weight"]), g.const("l0_ln1_b", w["layers.0.ln1.bias"])], axis=-1, epsilon=eps)
    resid = x
    for i in range(n_layers):
        p = f"layers.{i}."
        att = g.one(
            "Attention",
            [h, g.const(f"l{i}_qkv_w", w[p + "qkv.weight"].T.copy()), g.const(f"l{i}_qkv_b", w[p + "qkv.bias"]), valid],
            domain="com.microsoft",
            num_heads=heads,
            mask_filter_value=-1e9,
        )
        y = g.one("MatMul", [att, g.const(f"l{i}_proj_w", w[p + "proj.weight"].T.copy())])
        h2, _, _, resid = g.op(
            "SkipLayerNormalization",
            [y, resid, g.const(f"l{i}_ln2_w", w[p + "ln2.weight"]), g.const(f"l{i}_ln2_b", w[p + "ln2.bias"]), g.const(f"l{i}_proj_b", w[p + "proj.bias"])],
            4,
            domain="com.microsoft",
            epsilon=eps,
        )
        f1 = g.one("MatMul", [h2, g.const(f"l{i}_ff0_w", w[p + "ff.0.weight"].T.copy())])
        f1 = g.one("BiasGelu", [f1, g.const(f"l{i}_ff0_b", w[p + "ff.0.bias"])], domain="com.microsoft")
        f2 = g.one("MatMul", [f1, g.const(f"l{i}_ff2_w", w[p + "ff.2.weight"].T.copy())])
        nxt = f"layers.{i + 1}.ln1." if i + 1 < n_layers else "ln_out."
        h, _, _, resid = g.op(
            "SkipLayerNormalization",
            [f2, resid, g.const(f"l{i}_next_ln_w", w[nxt + "weight"]), g.const(f"l{i}_next_ln_b", w[nxt + "bias"]), g.const(f"l{i}_ff2_b", w[p + "ff.2.bias"])],
            4,
            domain="com.microsoft",
            epsilon=eps,
        )

    # --- readout at the last real node --------------------------------------
    n_real = g.one("ReduceSum", ["mask", sg_axes], keepdims=1)  # [B, 1]
    n_real = g.one("Max", [n_real, g.const("one_f", np.array(1.0, F32))])
    last_x = g.one("Cast", [g.one("Add", [n_real, g.const("one_more", np.array(1.0, F32))])], to=TensorProto.INT64)
    last_t = g.one("Cast", [g.one("Sub", [n_real, g.const("one_less", np.array(1.0, F32))])], to=TensorProto.INT64)
    hx = g.one("GatherND", [h, last_x], batch_dims=1)  # [B, dm]
    last = g.one("GatherND", ["tokens", last_t], batch_dims=1)  # [B, D]
    rel = g.one("Concat", [g.one("Sub", ["goal", last]), g.one("Sub", [last, "start"])], axis=1)
    # clamp(v / step, ±30) / 10 = clamp(v, ±30 step) / (10 step): the scale goes into the weights.
    rel = g.one("Clip", [rel, g.const("rel_lo", np.array(-30.0 * step, F32)), g.const("rel_hi", np.array(30.0 * step, F32))])
    w0 = w["head.0.weight"].T.copy()  # [dm + 2D, dm]
    w0[dm:] /= 10.0 * step
    hid = g.one("Gemm", [g.one("Concat", [hx, rel], axis=1), g.const("head0_w", w0.astype(F32)), g.const("head0_b", w["head.0.bias"])])
    hid = g.one("Gelu", [hid], approximate="none")
    # Output columns: logits K, steps K·T·D, raw spreads K·T·D (as trained).
    w2, b2 = w["head.2.weight"].T.astype(np.float64), w["head.2.bias"].astype(np.float64)
    ktd = k * hz * d
    # means[k, t] = step · Σ_{u ≤ t} steps[k, u]: a linear map of the step columns.
    cum = np.zeros((ktd, ktd))
    for kk in range(k):
        for t in range(hz):
            for u in range(t + 1):
                for dd in range(d):
                    cum[(kk * hz + u) * d + dd, (kk * hz + t) * d + dd] = step
    sl_l, sl_m, sl_s = slice(0, k), slice(k, k + ktd), slice(k + ktd, k + 2 * ktd)
    w_head = np.concatenate([w2[:, sl_l], w2[:, sl_m] @ cum, w2[:, sl_s] / 3.0], axis=1).astype(F32)
    b_head = np.concatenate([b2[sl_l], b2[sl_m] @ cum, b2[sl_s] / 3.0]).astype(F32)
    out = g.one("Gemm", [hid, g.const("head2_w", w_head), g.const("head2_b", b_head)])
    logits, means_flat, raw = g.op("Split", [out, g.const("split_head", np.array([k, ktd, ktd], np.int64))], 3, axis=1)
    shape = g.const("bktd", np.array([-1, k, hz, d], np.int64))
    log_horizon = 0.5 * np.log(np.arange(1, hz + 1, dtype=np.float64))
    offset = np.tile(np.repeat(math.log(step) + log_horizon - 1.0, d), k).astype(F32)
    ls = g.one("Add", [g.one("Mul", [g.one("Tanh", [raw]), g.const("three", np.array(3.0, F32))]), g.const("ls_offset", offset)])
    g.nodes.append(helper.make_node("Identity", [logits], ["logits"], name="logits_out"))
    g.nodes.append(helper.make_node("Reshape", [means_flat, shape], ["means"], name="means_out"))
    g.nodes.append(helper.make_node("Reshape", [ls, shape], ["log_stds"], name="log_stds_out"))

    grid_dims = ["GZ", "GY", "GX"][3 - d :]
    inputs = [
        helper.make_tensor_value_info("features", TensorProto.FLOAT, ["B", c, *grid_dims]),
        helper.make_tensor_value_info("tokens", TensorProto.FLOAT, ["B", "L", d]),
        helper.make_tensor_value_info("mask", TensorProto.FLOAT, ["B", "L"]),
        helper.make_tensor_value_info("start", TensorProto.FLOAT, ["B", d]),
        helper.make_tensor_value_info("goal", TensorProto.FLOAT, ["B", d]),
    ]
    outputs = [
        helper.make_tensor_value_info("logits", TensorProto.FLOAT, ["B", k]),
        helper.make_tensor_value_info("means", TensorProto.FLOAT, ["B", k, hz, d]),
        helper.make_tensor_value_info("log_stds", TensorProto.FLOAT, ["B", k, hz, d]),
    ]
    graph = helper.make_graph(g.nodes, "rrtformer_sampler_compact", inputs, outputs, g.inits)
    model = helper.make_model(
        graph, opset_imports=[helper.make_opsetid("", opset), helper.make_opsetid("com.microsoft", 1)], producer_name="rrtformer compact.py"
    )
    model.ir_version = 10  # onnxruntime 1.31 reads up to 13; 10 is what the exporter wrote
    onnx.checker.check_model(model)
    return model


def compact_encoder(model: onnx.ModelProto) -> onnx.ModelProto | None:
    """The encoder with its input centring (``occupancy − c``) folded into the
    first convolution's bias, or ``None`` where that would not be exact.

    ``conv(x − c) = conv(x) − c · Σ w`` holds at every output only when no
    output reads zero padding: the 3D encoder's first convolution (2³,
    stride 2, no padding) qualifies; the 2D one (5², padding 2) does not.
    It saves one pass over the whole input (50³ values).
    """
    init = {t.name: numpy_helper.to_array(t) for t in model.graph.initializer}
    nodes = list(model.graph.node)
    if len(nodes) < 2 or nodes[0].op_type != "Sub" or nodes[1].op_type != "Conv":
        return None
    sub, conv = nodes[0], nodes[1]
    graph_in = model.graph.input[0].name
    c = init.get(sub.input[1])
    pads = next((list(a.ints) for a in conv.attribute if a.name == "pads"), [])
    auto_pad = next((a.s for a in conv.attribute if a.name == "auto_pad"), b"NOTSET")
    uses = [n for n in nodes if sub.output[0] in n.input]
    if (
        sub.input[0] != graph_in
        or c is None
        or c.size != 1
        or any(pads)
        or auto_pad not in (b"NOTSET", b"VALID")
        or len(conv.input) < 3
        or uses != [conv]
    ):
        return None
    w = init[conv.input[1]].astype(np.float64)
    b = init[conv.input[2]].astype(np.float64)
    folded = (b - float(c) * w.reshape(w.shape[0], -1).sum(axis=1)).astype(F32)
    out = onnx.ModelProto()
    out.CopyFrom(model)
    g = out.graph
    del g.node[0]
    g.node[0].input[0] = graph_in
    g.node[0].input[2] = "first_conv_bias_centred"
    g.initializer.append(numpy_helper.from_array(folded, "first_conv_bias_centred"))
    still_used = {i for n in g.node for i in n.input}
    keep = [t for t in g.initializer if t.name in still_used]
    del g.initializer[:]
    g.initializer.extend(keep)
    onnx.checker.check_model(out)
    return out


def _session(model: onnx.ModelProto | str | Path):
    import onnxruntime as ort

    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    so.inter_op_num_threads = 1
    so.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
    src = model.SerializeToString() if isinstance(model, onnx.ModelProto) else str(model)
    return ort.InferenceSession(src, so, providers=["CPUExecutionProvider"])


def random_feed(rng: np.random.Generator, cfg: dict, b: int, l: int, n_real: list[int]) -> dict[str, np.ndarray]:
    """Random sampler inputs: features as an encoder could give them, branches
    left-aligned with ``n_real[i]`` real nodes and junk in the padding (the
    mask must hide it)."""
    d, c, size = cfg["dim"], cfg["feat_channels"], cfg["model_size"]
    side = -(-size // 4)
    feats = rng.normal(0.0, 1.0, (b, c) + (side,) * d).astype(F32)
    tokens = rng.uniform(-0.05, 1.05, (b, l, d)).astype(F32)
    mask = np.zeros((b, l), F32)
    for i, n in enumerate(n_real):
        mask[i, :n] = 1.0
    return {
        "features": feats,
        "tokens": tokens,
        "mask": mask,
        "start": rng.uniform(0, 1, (b, d)).astype(F32),
        "goal": rng.uniform(0, 1, (b, d)).astype(F32),
    }


def max_abs_diff(reference, compact, cfg: dict, seed: int = 0, rounds: int = 200) -> dict[str, float]:
    """Largest |reference − compact| per output over random branches: batch 1
    to 3, every branch length 1 … max_nodes, with and without padding."""
    rng = np.random.default_rng(seed)
    worst = {"logits": 0.0, "means": 0.0, "log_stds": 0.0}
    for r in range(rounds):
        b = 1 + r % 3
        l = 1 + r % cfg["max_nodes"]
        feed = random_feed(rng, cfg, b, l, [int(rng.integers(1, l + 1)) for _ in range(b)])
        for name, x, y in zip(worst, reference.run(None, feed), compact.run(None, feed)):
            if x.shape != y.shape:
                raise ValueError(f"{name}: shape {y.shape}, reference {x.shape}")
            worst[name] = max(worst[name], float(np.abs(x - y).max()))
    return worst


def us_per_call(session, cfg: dict, l: int, reps: int = 2000) -> float:
    feed = random_feed(np.random.default_rng(1), cfg, 1, l, [l])
    for _ in range(200):
        session.run(None, feed)
    t = time.perf_counter()
    for _ in range(reps):
        session.run(None, feed)
    return (time.perf_counter() - t) / reps * 1e6


def sha256(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--models", type=Path, default=Path("models"), help="folder with manifest.json and the graphs")
    ap.add_argument("--name", required=True, help="model name in the manifest (rrtformer2d, rrtformer3d)")
    ap.add_argument("--tolerance", type=float, default=1e-4, help="largest accepted |reference − compact|")
    a = ap.parse_args()

    man_path = a.models / "manifest.json"
    manifest = json.loads(man_path.read_text())
    entry = manifest["models"][a.name]
    cfg = entry["config"]
    files = entry["files"]
    ref_rel = files.get("sampler_exported", files["sampler"])["path"]
    ref_path = a.models / ref_rel
    ref_model = onnx.load(str(ref_path))
    compact = build_compact_sampler(weights_from_exported(ref_model, cfg), cfg)
    reference, fast = _session(ref_path), _session(compact)
    diffs = max_abs_diff(reference, fast, cfg)
    print(f"{a.name}: max |reference − compact| {diffs}")
    if max(diffs.values()) > a.tolerance:
        raise SystemExit(f"compact graph differs from the reference by more than {a.tolerance}")
    timing = {
        f"L{l}": {"reference_us": round(us_per_call(reference, cfg, l), 1), "compact_us": round(us_per_call(fast, cfg, l), 1)}
        for l in (1, cfg["max_nodes"] // 2, cfg["max_nodes"])
    }
    print(f"{a.name}: µs per call (python, batch 1, one thread) {timing}")

    enc_rel = files.get("encoder_exported", files["encoder"])["path"]
    enc_model = onnx.load(str(a.models / enc_rel))
    enc_compact = compact_encoder(enc_model)
    if enc_compact is not None:
        size = cfg["model_size"]
        channels = enc_model.graph.input[0].type.tensor_type.shape.dim[1].dim_value
        rng = np.random.default_rng(2)
        occ = (rng.random((1, channels) + (size,) * cfg["dim"]) < 0.3).astype(F32)
        ref_enc, fast_enc = _session(a.models / enc_rel), _session(enc_compact)
        enc_diff = float(np.abs(ref_enc.run(None, {"occupancy": occ})[0] - fast_enc.run(None, {"occupancy": occ})[0]).max())
        print(f"{a.name}: encoder with the centring folded, max |reference − compact| {enc_diff}")
        if enc_diff > a.tolerance:
            raise SystemExit(f"compact encoder differs from the reference by more than {a.tolerance}")
        enc_out = f"{a.name}.encoder.compact.onnx"
        onnx.save(enc_compact, str(a.models / enc_out))
        files["encoder_exported"] = {"path": enc_rel, "sha256": sha256(a.models / enc_rel)}
        files["encoder"] = {"path": enc_out, "sha256": sha256(a.models / enc_out)}
        entry["encoder_compact"] = {
            "tool": "models/training/compact.py",
            "reference": enc_rel,
            "change": "input centring folded into the first convolution's bias",
            "max_abs_diff_vs_reference": enc_diff,
        }

    out_rel = f"{a.name}.sampler.compact.onnx"
    onnx.save(compact, str(a.models / out_rel))
    files["sampler_exported"] = {"path": ref_rel, "sha256": sha256(ref_path)}
    files["sampler"] = {"path": out_rel, "sha256": sha256(a.models / out_rel)}
    entry["sampler_compact"] = {
        "tool": "models/training/compact.py",
        "reference": ref_rel,
        "nodes": {"reference": len(ref_model.graph.node), "compact": len(compact.graph.node)},
        "max_abs_diff_vs_reference": diffs,
        "python_us_per_call_batch1": timing,
    }
    man_path.write_text(json.dumps(manifest, indent=2) + "\n")
    print(f"wrote {a.models / out_rel} ({len(compact.graph.node)} nodes, reference {len(ref_model.graph.node)}) and {man_path}")


if __name__ == "__main__":
    main()
