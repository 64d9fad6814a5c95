"""The CARNet joint training step in plain PyTorch: the reference that
//benchmarks:train_step_vs_reference times ours against.

The same step as //benchmarks:train_step (models/carnet.h, models/carnet_loss.h):
encode the B*5 frames of B windows, run the GRU over latents 0..3 with the
latent of frame 0 as its initial state, decode the 5 reconstructions and the
4 predictions, loss = ((1 - MS-SSIM(recon)) + (1 - MS-SSIM(pred))) / 2 +
smooth-L1(predicted latents, latents 1..4, summed) / (B*4), backward, Adam
(lr 1e-3, weight decay 1e-4: the cpu profile's joint stage). The
architecture is read from the same text notation as
models/builtin_architectures.cc; MS-SSIM is the function of losses/ms_ssim.h
(pytorch_msssim's: 11-tap Gaussian, sigma 1.5, relu(cs) on the first levels
and relu(ssim) on the last, zero-padded 2x2 average pooling between levels,
the level weights renormalised when an image allows fewer than 5 levels).

Timing (one JSON line; frames_per_s counts input frames, batch x 5):
    /usr/bin/python3 train_step.py --size=64 --batch=32 --threads=1 --steps=4
Checking our step's loss: //benchmarks:train_step --dump_first_step=F.pt
writes its initial weights, its frames and its first loss; then
    /usr/bin/python3 train_step.py --check=F.pt
loads them into these modules, computes the loss of the same batch and
prints both (exit 1 when they differ by more than --tolerance).
Needs PyTorch (Debian: apt-get install python3-torch, or bash ci/setup --with-reference).
"""
import argparse
import json
import re
import sys
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

FRAMES = 5  # frames per window

# models/builtin_architectures.cc, in its notation: C(in>out,k,stride,pad),
# T(in>out,k,stride,pad,output_pad), BN<n>, R.
ARCHITECTURES = {
    64: (
        "C(1>8,3,2,1) BN8 R C(8>8,3,1,1) BN8 R C(8>16,3,2,1) BN16 R C(16>16,3,1,1) BN16 R "
        "C(16>32,3,2,1) BN32 R C(32>32,3,1,1) BN32 R C(32>64,3,2,1) BN64 R C(64>64,3,1,1) BN64 R "
        "C(64>128,3,2,0) BN128 R",
        "T(128>64,3,2,0,1) BN64 R C(64>64,3,1,1) BN64 R T(64>32,3,2,1,1) BN32 R C(32>32,3,1,1) BN32 R "
        "T(32>16,3,2,1,1) BN16 R C(16>16,3,1,1) BN16 R T(16>8,3,2,1,1) BN8 R C(8>8,3,1,1) BN8 R "
        "T(8>1,3,2,1,1) BN1 R",
    ),
    256: (
        "C(1>2,3,2,1) BN2 R C(2>2,3,1,1) BN2 R C(2>4,3,2,1) BN4 R C(4>4,3,1,1) BN4 R "
        "C(4>8,3,2,1) BN8 R C(8>8,3,1,1) BN8 R C(8>16,3,2,1) BN16 R C(16>16,3,1,1) BN16 R "
        "C(16>32,3,2,1) BN32 R C(32>32,3,1,1) BN32 R C(32>64,3,2,1) BN64 R C(64>64,3,1,1) BN64 R "
        "C(64>128,3,2,0) BN128 R",
        "T(128>64,3,2,0,1) BN64 R C(64>64,3,1,1) BN64 R T(64>32,3,2,1,1) BN32 R C(32>32,3,1,1) BN32 R "
        "T(32>16,3,2,1,1) BN16 R C(16>16,3,1,1) BN16 R T(16>8,3,2,1,1) BN8 R C(8>8,3,1,1) BN8 R "
        "T(8>4,3,2,1,1) BN4 R C(4>4,3,1,1) BN4 R T(4>2,3,2,1,1) BN2 R C(2>2,3,1,1) BN2 R "
        "T(2>1,3,2,1,1) BN1 R",
    ),
}
LATENT = 128
MS_SSIM_WEIGHTS = [0.0448, 0.2856, 0.3001, 0.2363, 0.1333]


def layers(text):
    """nn.Sequential of one architecture line."""
    out = []
    for token in text.split():
        m = re.fullmatch(r"([CT])\((\d+)>(\d+),(\d+),(\d+),(\d+)(?:,(\d+))?\)", token)
        if m:
            kind, cin, cout, k, s, p, op = m.groups()
            cin, cout, k, s, p = int(cin), int(cout), int(k), int(s), int(p)
            out.append(nn.Conv2d(cin, cout, k, s, p) if kind == "C" else
                       nn.ConvTranspose2d(cin, cout, k, s, p, output_padding=int(op)))
        elif token.startswith("BN"):
            out.append(nn.BatchNorm2d(int(token[2:])))
        elif token == "R":
            out.append(nn.ReLU())
        else:
            raise ValueError(f"unknown layer token {token!r}")
    return nn.Sequential(*out)


class Autoencoder(nn.Module):
    def __init__(self, size):
        super().__init__()
        enc, dec = ARCHITECTURES[size]
        self.encoder, self.decoder = layers(enc), layers(dec)


class Carnet(nn.Module):
    """Module names as ours (models/carnet.cc), so our state dict loads as is."""

    def __init__(self, size):
        super().__init__()
        self.autoencoder = Autoencoder(size)
        self.rnn = nn.GRU(LATENT, LATENT, batch_first=True)


def max_levels(side, window=11):
    """losses/ms_ssim.h MaxLevelsFor: the most levels (<= 5) a side allows."""
    n = 0
    while n < 5 and side > (window - 1) * 2 ** n:
        n += 1
    return n


def ms_ssim(x, y, levels, window=11, sigma=1.5):
    """Mean MS-SSIM of two (N, 1, H, W) batches with values in [0, 1]."""
    c = torch.arange(window, dtype=x.dtype) - window // 2
    g = torch.exp(-c ** 2 / (2 * sigma ** 2))
    g = g / g.sum()
    along_w, along_h = g.view(1, 1, 1, -1), g.view(1, 1, -1, 1)

    def blur(t):
        return F.conv2d(F.conv2d(t, along_w), along_h)

    c1, c2 = 0.01 ** 2, 0.03 ** 2
    weights = torch.tensor(MS_SSIM_WEIGHTS[:levels], dtype=x.dtype)
    weights = weights / weights.sum()
    values = []
    for level in range(levels):
        mx, my = blur(x), blur(y)
        vx, vy, cov = blur(x * x) - mx * mx, blur(y * y) - my * my, blur(x * y) - mx * my
        cs = (2 * cov + c2) / (vx + vy + c2)
        if level < levels - 1:
            values.append(F.relu(cs.flatten(2).mean(-1)))
            pad = [s % 2 for s in x.shape[2:]]
            x, y = F.avg_pool2d(x, 2, padding=pad), F.avg_pool2d(y, 2, padding=pad)
        else:
            ssim = (2 * mx * my + c1) / (mx * mx + my * my + c1) * cs
            values.append(F.relu(ssim.flatten(2).mean(-1)))
    stacked = torch.stack(values, 0)  # (levels, N, C)
    return torch.prod(stacked ** weights.view(-1, 1, 1), 0).mean()


def carnet_loss(model, frames, levels):
    """The loss of one batch of windows (B, 5, 1, S, S); also its three terms."""
    batch, size = frames.shape[0], frames.shape[-1]
    flat = frames.reshape(-1, 1, size, size)
    latents = model.autoencoder.encoder(flat).flatten(1)
    recon = model.autoencoder.decoder(latents[:, :, None, None])
    latents = latents.view(batch, FRAMES, -1)
    predicted, _ = model.rnn(latents[:, :-1], latents[:, 0][None].contiguous())
    pred_images = model.autoencoder.decoder(predicted.reshape(-1, LATENT)[:, :, None, None])
    ae = 1 - ms_ssim(recon, flat, levels)
    pred = 1 - ms_ssim(pred_images, frames[:, 1:].reshape(-1, 1, size, size), levels)
    latent = F.smooth_l1_loss(predicted, latents[:, 1:], reduction="sum", beta=1.0) / (batch * (FRAMES - 1))
    return (ae + pred) / 2 + latent, {"ae": ae.item(), "pred": pred.item(), "latent": latent.item()}


def make_optimizer(model):
    return torch.optim.Adam(model.parameters(), lr=1e-3, weight_decay=1e-4)


def check(path, tolerance):
    """Our first step's loss against this one on the same weights and frames."""
    saved = torch.load(path)
    size = int(saved["frames"].shape[-1])
    model = Carnet(size)
    state = {k[len("param."):]: v for k, v in saved.items() if k.startswith("param.")}
    model.load_state_dict(state, strict=True)  # every name and shape must match
    model.train()
    loss, terms = carnet_loss(model, saved["frames"], max_levels(size))
    ours = float(saved["loss_total"])
    ok = abs(loss.item() - ours) <= tolerance
    print(json.dumps({"check": "train_step_loss", "size": size, "batch_windows": int(saved["frames"].shape[0]),
                      "reference_loss": loss.item(), "ours_loss": ours, "difference": loss.item() - ours,
                      "tolerance": tolerance, "reference_terms": terms, "ok": ok}))
    return 0 if ok else 1


def time_steps(size, batch, steps, warmup, threads, seed):
    torch.set_num_threads(threads)
    torch.manual_seed(seed)
    model = Carnet(size)
    model.train()
    optimizer = make_optimizer(model)
    frames = torch.rand(batch, FRAMES, 1, size, size)
    levels = max_levels(size)

    def step():
        optimizer.zero_grad()
        loss, _ = carnet_loss(model, frames, levels)
        loss.backward()
        optimizer.step()
        return loss.item()

    for _ in range(warmup):
        step()
    start = time.perf_counter()
    for _ in range(steps):
        last = step()
    step_s = (time.perf_counter() - start) / steps
    print(json.dumps({"benchmark": "train_step_reference", "impl": "pytorch (python)", "torch": torch.__version__,
                      "threads": threads, "batch_windows": batch, "size": size, "ms_ssim_levels": levels,
                      "steps": steps, "step_s": step_s, "frames_per_s": batch * FRAMES / step_s,
                      "last_loss": last, "params": sum(p.numel() for p in model.parameters())}))
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--size", type=int, default=256, choices=sorted(ARCHITECTURES))
    ap.add_argument("--batch", type=int, default=8)
    ap.add_argument("--steps", type=int, default=4)
    ap.add_argument("--warmup", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--check", default="", help="a file of //benchmarks:train_step --dump_first_step")
    ap.add_argument("--tolerance", type=float, default=5e-4)
    a = ap.parse_args()
    if a.check:
        torch.set_num_threads(a.threads)
        return check(a.check, a.tolerance)
    for name in ("batch", "steps", "threads"):
        if getattr(a, name) < 1:
            ap.error(f"--{name} must be at least 1, got {getattr(a, name)}")
    return time_steps(a.size, a.batch, a.steps, a.warmup, a.threads, a.seed)


if __name__ == "__main__":
    sys.exit(main())
