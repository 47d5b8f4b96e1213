"""Convention checks for the model (no data needed, a few seconds on CPU).

    python -m models.training.test_model

* ``grid_sample`` axis order and ``align_corners=False``: a feature map whose
  value is the x (resp. y, z) cell index reads back ``u·S − 0.5`` at
  normalised coordinate ``u``, for every axis, 2D and 3D.
* Padding is inert: changing padded token values or adding padded slots
  leaves the output unchanged (key-padding mask + last-real-token readout).
* The readout is at the last real token: changing the newest real node
  changes the output.
"""

from __future__ import annotations

import torch

from .rrtformer_model import ModelConfig, NodeSampler, mixture_nll


def check_gather(dim: int) -> None:
    cfg = ModelConfig.default_for(dim)
    cfg.feat_channels = dim
    smp = NodeSampler(cfg)
    s = 16
    idx = torch.arange(s, dtype=torch.float32) + 0.5  # cell centre, in cells
    grids = torch.meshgrid(*([idx] * dim), indexing="ij")  # array axes: (y, x) or (z, y, x)
    # channel c holds the coordinate of axis c (x first) = array axis dim-1-c
    feats = torch.stack([grids[dim - 1 - c] for c in range(dim)]).unsqueeze(0)
    coords = torch.rand(1, 20, dim) * 0.8 + 0.1
    got = smp.gather(feats, coords)[0]  # [N, C]
    want = coords[0] * s
    err = (got - want).abs().max().item()
    assert err < 1e-4, f"{dim}D gather axis/align mismatch: {err}"


def check_mask_and_readout(dim: int, horizon: int = 1, region_grid: int = 0) -> None:
    torch.manual_seed(0)
    cfg = ModelConfig.default_for(dim)
    cfg.horizon, cfg.region_grid = horizon, region_grid
    smp = NodeSampler(cfg).eval()
    spatial = (25, 25) if dim == 2 else (13, 13, 13)
    feats = torch.randn(2, cfg.feat_channels, *spatial)
    L = 8
    tokens = torch.rand(2, L, dim)
    mask = torch.zeros(2, L)
    mask[0, :5] = 1
    mask[1, :1] = 1
    start, goal = torch.rand(2, dim), torch.rand(2, dim)
    with torch.no_grad():
        ref = smp(feats, tokens, mask, start, goal)
        t2 = tokens.clone()
        t2[0, 5:] = 0.123
        t2[1, 1:] = 0.9
        same = smp(feats, t2, mask, start, goal)
        longer = smp(feats, torch.cat([tokens, torch.rand(2, 4, dim)], 1), torch.cat([mask, torch.zeros(2, 4)], 1), start, goal)
        t3 = tokens.clone()
        t3[0, 4] += 0.05
        moved = smp(feats, t3, mask, start, goal)
    for a, b, c in zip(ref, same, longer):
        assert torch.allclose(a, b, atol=1e-5) and torch.allclose(a, c, atol=1e-5), f"{dim}D padding leaks into output"
    assert not torch.allclose(ref[0][0], moved[0][0]), f"{dim}D readout ignores the last real token"
    k = cfg.n_components
    assert ref[1].shape == (2, k, horizon, dim) and ref[2].shape == (2, k, horizon, dim), ref[1].shape
    nll = mixture_nll(*ref, torch.zeros(2, horizon, dim))
    assert torch.isfinite(nll).all()
    if region_grid:
        # The region tokens read the map: a change far from every token moves the output.
        f2 = feats.clone()
        f2[..., -3:, -3:] += 5.0
        with torch.no_grad():
            far = smp(f2, tokens * 0.2, mask, start * 0.2, goal * 0.2)
            near = smp(feats, tokens * 0.2, mask, start * 0.2, goal * 0.2)
        assert not torch.allclose(far[1], near[1]), f"{dim}D region tokens do not reach the output"


def main() -> None:
    for dim in (2, 3):
        check_gather(dim)
        check_mask_and_readout(dim)
        check_mask_and_readout(dim, horizon=6)
    check_mask_and_readout(2, horizon=6, region_grid=5)
    print("ok: gather axes/align_corners, padding mask, last-real-token readout, trajectory shapes, region tokens (2D, 3D)")


if __name__ == "__main__":
    main()
