#!/usr/bin/env python3
"""Training-step benchmark: the default odg-model configuration in PyTorch vs burn, one run.

This is a PyTorch re-implementation of the same small architecture as crates/model with the
default `OdgModelConfig` (PointNet++ MSG 256/64 centres, DiT 128 wide x 6 blocks x 4 heads,
minilm-views fusion 128 x 6 layers, affordance head 128); the parameter count printed for
each side must agree. Both sides time one full step: forward (PointNet++ with FPS/ball query,
fusion transformer, DiT, affordance head), flow + focal + Dice loss, backward, AdamW update.
The frozen MiniLM is not part of the step on either side (its token states are an input, as
the trainer computes them once per instruction).

    python3 -m venv /tmp/model-venv && /tmp/model-venv/bin/pip install torch
    cargo build --release -p odg-model --example bench_train_step
    /tmp/model-venv/bin/python scripts/model_bench_torch.py \
        --rust-bin target/release/examples/bench_train_step --batch 8 --steps 10
"""
import argparse
import json
import math
import subprocess
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

ACTION_DIM = 31
CONFIG = {
    "num_points": 2048,
    "stage1": {"centres": 256, "radii": [0.1, 0.2, 0.4], "neighbours": [8, 16, 32],
               "widths": [[16, 32], [16, 32], [32, 64]]},
    "stage2": {"centres": 64, "radii": [0.4, 0.8], "neighbours": [16, 32],
               "widths": [[64, 64], [64, 128]]},
    "global": [128, 256], "fp3": [128], "fp2": [128], "fp1": [64],
    "dit": {"hidden": 128, "depth": 6, "heads": 4, "mlp_ratio": 4, "dropout": 0.1,
            "queries": 8, "time_dim": 128, "time_scale": 1000.0},
    "enc": {"text": 384, "views": 3, "image": 64, "patch": 16, "width": 128, "heads": 4,
            "layers": 6, "mlp_ratio": 4},
    "aff": {"fusion": 128, "heads": 4, "point_emb": 128},
}
MASKED = -1.0e9


class SharedMlp(nn.Module):
    def __init__(self, d_in, widths):
        super().__init__()
        layers = []
        for w in widths:
            layers += [nn.Linear(d_in, w), nn.LayerNorm(w), nn.ReLU()]
            d_in = w
        self.net = nn.Sequential(*layers)

    def forward(self, x):
        return self.net(x)


def fps(xyz, m):
    """Farthest point sampling from point 0: xyz [B, N, 3] -> indices [B, m]."""
    b, n, _ = xyz.shape
    idx = torch.zeros(b, m, dtype=torch.long)
    dist = torch.full((b, n), float("inf"))
    cur = torch.zeros(b, dtype=torch.long)
    ar = torch.arange(b)
    for i in range(m):
        idx[:, i] = cur
        c = xyz[ar, cur].unsqueeze(1)
        dist = torch.minimum(dist, ((xyz - c) ** 2).sum(-1))
        cur = dist.argmax(-1)
    return idx


def ball_query(xyz, centres, r, k):
    """First k points (index order) within r of each centre, padded with the first: [B, M, k]."""
    b, n, _ = xyz.shape
    d2 = torch.cdist(centres, xyz) ** 2
    idx = torch.arange(n).view(1, 1, n).expand(b, centres.shape[1], n).clone()
    idx[d2 >= r * r] = n
    idx = idx.sort(-1).values[:, :, :k]
    first = idx[:, :, :1].expand_as(idx)
    return torch.where(idx == n, first, idx)


def gather(x, idx):
    """x [B, N, C], idx [B, ...] -> [B, ..., C]."""
    b = x.shape[0]
    flat = idx.reshape(b, -1)
    out = torch.gather(x, 1, flat.unsqueeze(-1).expand(-1, -1, x.shape[-1]))
    return out.view(*idx.shape, x.shape[-1])


class SetAbstraction(nn.Module):
    def __init__(self, cfg, d_in):
        super().__init__()
        self.cfg = cfg
        self.scales = nn.ModuleList(SharedMlp(d_in + 3, w) for w in cfg["widths"])

    def forward(self, xyz, feats):
        with torch.no_grad():
            cidx = fps(xyz, self.cfg["centres"])
        centres = gather(xyz, cidx)
        pooled = []
        for s, mlp in enumerate(self.scales):
            with torch.no_grad():
                nidx = ball_query(xyz, centres, self.cfg["radii"][s], self.cfg["neighbours"][s])
            g = torch.cat([gather(xyz, nidx) - centres.unsqueeze(2), gather(feats, nidx)], -1)
            pooled.append(mlp(g).max(2).values)
        return centres, torch.cat(pooled, -1)


def interpolate(feats, src, dst):
    with torch.no_grad():
        d = torch.cdist(dst, src)
        dist, idx = d.topk(3, dim=-1, largest=False)
        w = 1.0 / (dist + 1e-8)
        w = w / w.sum(-1, keepdim=True)
    return (gather(feats, idx) * w.unsqueeze(-1)).sum(2)


class Attention(nn.Module):
    def __init__(self, d, d_q, d_kv, heads):
        super().__init__()
        self.q, self.k, self.v, self.o = nn.Linear(d_q, d), nn.Linear(d_kv, d), nn.Linear(d_kv, d), nn.Linear(d, d)
        self.h = heads

    def forward(self, x, ctx, bias=None):
        b, l, _ = x.shape
        s = ctx.shape[1]
        q = self.q(x).view(b, l, self.h, -1).transpose(1, 2)
        k = self.k(ctx).view(b, s, self.h, -1).transpose(1, 2)
        v = self.v(ctx).view(b, s, self.h, -1).transpose(1, 2)
        logits = q @ k.transpose(2, 3) / math.sqrt(q.shape[-1])
        if bias is not None:
            logits = logits + bias
        out = logits.softmax(-1) @ v
        return self.o(out.transpose(1, 2).reshape(b, l, -1))


class Mlp(nn.Module):
    def __init__(self, d, r, p):
        super().__init__()
        self.up, self.down, self.drop = nn.Linear(d, d * r), nn.Linear(d * r, d), nn.Dropout(p)

    def forward(self, x):
        return self.down(self.drop(F.gelu(self.up(x))))


def ln0(x):
    return F.layer_norm(x, x.shape[-1:], eps=1e-6)


def modulate(x, shift, scale):
    return x * (1 + scale.unsqueeze(1)) + shift.unsqueeze(1)


class DitBlock(nn.Module):
    def __init__(self, h, d_vl, heads, r, p, cross):
        super().__init__()
        self.cross = cross
        self.mod = nn.Linear(h, 4 * h)
        self.ctx_norm = nn.LayerNorm(d_vl) if cross else None
        self.attn = Attention(h, h, d_vl if cross else h, heads)
        self.mlp = Mlp(h, r, p)
        self.drop = nn.Dropout(p)

    def forward(self, x, c, ctx, ctx_bias, causal):
        s1, c1, s2, c2 = self.mod(F.silu(c)).chunk(4, -1)
        h = modulate(ln0(x), s1, c1)
        a = self.attn(h, self.ctx_norm(ctx), ctx_bias) if self.cross else self.attn(h, h, causal)
        x = x + self.drop(a)
        return x + self.drop(self.mlp(modulate(ln0(x), s2, c2)))


class Model(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        e, d, a = cfg["enc"], cfg["dit"], cfg["aff"]
        w, h = e["width"], d["hidden"]
        c1 = sum(x[-1] for x in cfg["stage1"]["widths"])
        c2 = sum(x[-1] for x in cfg["stage2"]["widths"])
        tok = cfg["global"][-1]
        f = a["fusion"]
        self.cfg = cfg
        # encoder
        p = e["patch"]
        self.patch = nn.Linear(3 * p * p, w)
        self.patch_pos = nn.Parameter(torch.randn((e["image"] // p) ** 2, w) * 0.02)
        self.view_emb = nn.Parameter(torch.randn(e["views"], w) * 0.02)
        self.text_proj = nn.Linear(e["text"], w)
        self.fusion = nn.ModuleList(nn.ModuleDict({
            "n1": nn.LayerNorm(w), "attn": Attention(w, w, w, e["heads"]), "n2": nn.LayerNorm(w),
            "mlp": Mlp(w, e["mlp_ratio"], 0.0)}) for _ in range(e["layers"]))
        # pointnet
        self.sa1 = SetAbstraction(cfg["stage1"], 3)
        self.sa2 = SetAbstraction(cfg["stage2"], c1)
        self.glob = SharedMlp(c2 + 3, cfg["global"])
        self.tok_norm = nn.LayerNorm(tok)
        self.fp3 = SharedMlp(c2 + tok + f, cfg["fp3"])
        self.fp2 = SharedMlp(cfg["fp3"][-1] + c1 + f, cfg["fp2"])
        self.fp1 = SharedMlp(cfg["fp2"][-1] + 6 + f, cfg["fp1"])
        # dit
        self.action_in = nn.Linear(ACTION_DIM, h)
        self.point_in = nn.Linear(tok, h)
        self.queries = nn.Parameter(torch.randn(d["queries"], h) * 0.02)
        self.pos = nn.Parameter(torch.randn(d["queries"] + 2, h) * 0.02)
        self.t1, self.t2 = nn.Linear(d["time_dim"], h), nn.Linear(h, h)
        self.blocks = nn.ModuleList(DitBlock(h, w, d["heads"], d["mlp_ratio"], d["dropout"], i % 2 == 0)
                                    for i in range(d["depth"]))
        self.final_mod = nn.Linear(h, 2 * h)
        self.dec1, self.dec2 = nn.Linear(h, h), nn.Linear(h, ACTION_DIM)
        # affordance
        self.aq = nn.Linear(tok, f)
        self.a_ctx_norm = nn.LayerNorm(w)
        self.a_attn = Attention(f, f, w, a["heads"])
        self.a_norm = nn.LayerNorm(f)
        self.a_mlp = Mlp(f, 4, 0.0)
        self.pt_emb = nn.Linear(cfg["fp1"][-1], a["point_emb"])
        self.cls = nn.Linear(a["point_emb"], 1)

    def encode_views(self, text, text_valid, views):
        b, v, c, hh, ww = views.shape
        p = self.cfg["enc"]["patch"]
        x = views.view(b, v, c, hh // p, p, ww // p, p).permute(0, 1, 3, 5, 2, 4, 6)
        x = x.reshape(b, v, (hh // p) * (ww // p), c * p * p)
        x = self.patch(x) + self.patch_pos.unsqueeze(0).unsqueeze(0) + self.view_emb.view(1, v, 1, -1)
        x = torch.cat([self.text_proj(text), x.reshape(b, -1, x.shape[-1])], 1)
        valid = torch.cat([text_valid, torch.ones(b, x.shape[1] - text.shape[1])], 1)
        bias = ((1 - valid) * MASKED).view(b, 1, 1, -1)
        hs = []
        for layer in self.fusion:
            hn = layer["n1"](x)
            x = x + layer["attn"](hn, hn, bias)
            x = x + layer["mlp"](layer["n2"](x))
            hs.append(x)
        return hs, bias

    def forward(self, points, views, text, text_valid, a_t, t):
        hs, bias = self.encode_views(text, text_valid, views)
        xyz, rgb = points[..., :3], points[..., 3:]
        l1_xyz, l1 = self.sa1(xyz, rgb)
        l2_xyz, l2 = self.sa2(l1_xyz, l1)
        token = self.tok_norm(self.glob(torch.cat([l2_xyz, l2], -1)).max(1).values)
        # dit
        b = points.shape[0]
        d = self.cfg["dit"]
        half = d["time_dim"] // 2
        freqs = torch.exp(-math.log(10000.0) * torch.arange(half) / half)
        args = (t * d["time_scale"]).unsqueeze(1) * freqs.unsqueeze(0)
        c = self.t2(F.silu(self.t1(torch.cat([args.cos(), args.sin()], 1))))
        x = torch.cat([self.point_in(token).unsqueeze(1), self.queries.unsqueeze(0).expand(b, -1, -1),
                       self.action_in(a_t).unsqueeze(1)], 1) + self.pos.unsqueeze(0)
        seq = x.shape[1]
        causal = torch.triu(torch.full((seq, seq), MASKED), 1).view(1, 1, seq, seq)
        for i, blk in enumerate(self.blocks):
            x = blk(x, c, hs[i], bias, causal)
        sh, sc = self.final_mod(F.silu(c)).chunk(2, -1)
        last = modulate(ln0(x[:, -1:]), sh, sc).squeeze(1)
        velocity = self.dec2(F.silu(self.dec1(last)))
        # affordance
        q = self.aq(token).unsqueeze(1)
        fx = q + self.a_attn(q, self.a_ctx_norm(hs[-1]), bias)
        fused = (fx + self.a_mlp(self.a_norm(fx))).squeeze(1)
        m2, m1, n = l2.shape[1], l1.shape[1], points.shape[1]
        f3 = self.fp3(torch.cat([l2, token.unsqueeze(1).expand(-1, m2, -1), fused.unsqueeze(1).expand(-1, m2, -1)], -1))
        f2 = self.fp2(torch.cat([interpolate(f3, l2_xyz, l1_xyz), l1, fused.unsqueeze(1).expand(-1, m1, -1)], -1))
        f1 = self.fp1(torch.cat([interpolate(f2, l1_xyz, xyz), points, fused.unsqueeze(1).expand(-1, n, -1)], -1))
        logits = self.cls(F.relu(self.pt_emb(f1))).squeeze(-1)
        return velocity, logits


def losses(velocity, target, logits, labels):
    act = ((velocity - target) ** 2).mean()
    p = torch.sigmoid(logits)
    focal = -(0.5 * labels * (1 - p) ** 2 * F.logsigmoid(logits)
              + 0.5 * (1 - labels) * p ** 2 * F.logsigmoid(-logits)).mean()
    dice = (1 - (2 * (p * labels).sum(1) + 1) / (p.sum(1) + labels.sum(1) + 1)).mean()
    return act + 0.3 * (focal + dice)


def make_batch(b, gen):
    n, e = CONFIG["num_points"], CONFIG["enc"]
    xyz = (torch.rand(b, n, 3, generator=gen) - 0.5) * 0.2
    points = torch.cat([xyz, torch.rand(b, n, 3, generator=gen)], -1)
    views = torch.rand(b, e["views"], 3, e["image"], e["image"], generator=gen)
    text = torch.randn(b, 16, 384, generator=gen)
    text_valid = torch.ones(b, 16)
    actions = torch.randn(b, ACTION_DIM, generator=gen)
    labels = (xyz[..., 0] > 0).float()
    return points, views, text, text_valid, actions, labels


def bench_torch(batch, steps, warmup):
    torch.manual_seed(0)
    gen = torch.Generator().manual_seed(0)
    model = Model(CONFIG)
    n_params = sum(p.numel() for p in model.parameters())
    opt = torch.optim.AdamW(model.parameters(), lr=1e-3, betas=(0.9, 0.999), eps=1e-8, weight_decay=1e-4)
    points, views, text, text_valid, actions, labels = make_batch(batch, gen)
    beta = torch.distributions.Beta(2.0, 1.0)
    times = []
    for i in range(warmup + steps):
        start = time.perf_counter()
        t = beta.sample((batch,))
        a0 = torch.randn(batch, ACTION_DIM, generator=gen)
        a_t = (1 - t).unsqueeze(1) * a0 + t.unsqueeze(1) * actions
        velocity, logits = model(points, views, text, text_valid, a_t, t)
        loss = losses(velocity, actions - a0, logits, labels)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        for p in model.parameters():  # burn clips each parameter tensor's norm
            torch.nn.utils.clip_grad_norm_([p], 1.0)
        opt.step()
        if i >= warmup:
            times.append(time.perf_counter() - start)
    times.sort()
    return {"impl": "pytorch", "version": torch.__version__, "threads": torch.get_num_threads(),
            "params": n_params, "batch": batch, "steps": steps,
            "median_ms": 1000 * times[len(times) // 2], "mean_ms": 1000 * sum(times) / len(times),
            "last_loss": loss.item()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batch", type=int, default=8)
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--warmup", type=int, default=2)
    ap.add_argument("--rust-bin", help="path of the built bench_train_step example to run alongside")
    args = ap.parse_args()
    results = []
    if args.rust_bin:
        out = subprocess.run([args.rust_bin, "--batch", str(args.batch), "--steps", str(args.steps),
                              "--warmup", str(args.warmup)], check=True, capture_output=True, text=True)
        results.append(json.loads(out.stdout.strip().splitlines()[-1]))
    results.append(bench_torch(args.batch, args.steps, args.warmup))
    for r in results:
        print(json.dumps(r))
    if len(results) == 2:
        rust, pt = results
        print(f"params: burn {rust['params']}  pytorch {pt['params']}")
        print(f"median step: burn {rust['median_ms']:.1f} ms  pytorch {pt['median_ms']:.1f} ms  "
              f"ratio pytorch/burn {pt['median_ms'] / rust['median_ms']:.2f}")


if __name__ == "__main__":
    main()
