#!/usr/bin/python3
"""The paper model's training step in PyTorch: the peer `emovae bench train` (its default,
--variant paper) is measured against (docs/performance.md). Not part of the build or the tests;
needs Debian's python3-torch.

The same model and step as host/model/vae.h with the paper objective (docs/method.md, "Model",
"Objectives"): content and style encoders [x (132) | one-hot (5)] -> 216 -> 648 -> 216 -> 6
(mu, log var), ReLU between layers; z = mu + exp(log var / 2) eps; z_mix = (1 - a) z_c
+ a AdaIN(z_c, z_s) over the batch (a 0.3, eps 1e-5); the decoder [z (3) | one-hot (5)] -> 216
-> 648 -> 216 -> 132, tanh, over the rows [z_c; z_s; z_mix]; loss MSE(c) + MSE(s) + MSE(mix vs
the content) + 0.001 (KL_c + KL_s); Adam lr 1e-4. B pairs a step: B content and B style frames.

    python3 bench/pytorch_peer.py [--threads 1 2] [--batches 256 1024]

prints pairs per second (median of --repeats timed steps after warm-up) per batch and thread count.
Its best configuration on the 2-core AVX-512 machine of docs/performance.md, 1.5-2.8 times its
default there: the allocator kept from returning memory to the system at every step, OpenBLAS
(PyTorch's BLAS through Debian's libblas.so.3) on one thread of its own and its AVX-512 kernels:

    MALLOC_MMAP_THRESHOLD_=1073741824 MALLOC_TRIM_THRESHOLD_=1073741824 MALLOC_TOP_PAD_=268435456 \
    OPENBLAS_NUM_THREADS=1 OPENBLAS_CORETYPE=SkylakeX python3 bench/pytorch_peer.py
"""
import argparse
import statistics
import time

import torch
from torch import nn

FEATURES, LABELS, LATENT, HIDDEN = 132, 5, 3, (216, 648, 216)


def mlp(inputs, outputs):
    sizes = (inputs, *HIDDEN, outputs)
    layers = []
    for i in range(len(sizes) - 1):
        layers.append(nn.Linear(sizes[i], sizes[i + 1]))
        if i + 2 < len(sizes):
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


class PaperVae(nn.Module):
    def __init__(self):
        super().__init__()
        self.content, self.style = mlp(FEATURES + LABELS, 2 * LATENT), mlp(FEATURES + LABELS, 2 * LATENT)
        self.decoder = mlp(LATENT + LABELS, FEATURES)

    def loss(self, xc, xs, normal, emotion, alpha=0.3, beta=0.001):
        def encode(encoder, x, label):
            mu, logvar = encoder(torch.cat([x, label], 1)).chunk(2, 1)
            z = mu + torch.exp(0.5 * logvar) * torch.randn_like(mu)
            return z, -0.5 * torch.sum(1 + logvar - mu * mu - torch.exp(logvar), 1).mean()
        zc, kl_c = encode(self.content, xc, normal)
        zs, kl_s = encode(self.style, xs, emotion)
        mc, sc = zc.mean(0), torch.sqrt(zc.var(0, unbiased=False) + 1e-5)
        ms, ss = zs.mean(0), torch.sqrt(zs.var(0, unbiased=False) + 1e-5)
        zmix = (1 - alpha) * zc + alpha * (ss * (zc - mc) / sc + ms)
        out = torch.tanh(self.decoder(torch.cat([torch.cat([zc, zs, zmix]), torch.cat([normal, emotion, emotion])], 1)))
        yc, ys, ymix = out.chunk(3)
        mse = nn.functional.mse_loss
        return mse(yc, xc) + mse(ys, xs) + mse(ymix, xc) + beta * (kl_c + kl_s)


def pairs_per_second(batch, repeats):
    torch.manual_seed(1)
    model = PaperVae()
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-4)
    xc, xs = torch.rand(batch, FEATURES) * 2 - 1, torch.rand(batch, FEATURES) * 2 - 1
    normal = torch.zeros(batch, LABELS)
    normal[:, 0] = 1
    emotion = torch.zeros(batch, LABELS)
    emotion[:, 3] = 1

    def step():
        optimizer.zero_grad(set_to_none=True)
        model.loss(xc, xs, normal, emotion).backward()
        optimizer.step()
    for _ in range(20):  # warm-up: allocations, the allocator's caches
        step()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        step()
        times.append(time.perf_counter() - start)
    return batch / statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--batches", type=int, nargs="+", default=[256, 1024])
    parser.add_argument("--repeats", type=int, default=200)
    args = parser.parse_args()
    print(f"PyTorch {torch.__version__}, {torch.backends.cpu.get_cpu_capability() if hasattr(torch.backends, 'cpu') else ''}")
    print("| batch | threads | pairs/s |\n|---|---|---|")
    for batch in args.batches:
        for threads in args.threads:
            torch.set_num_threads(threads)
            print(f"| {batch} | {threads} | {pairs_per_second(batch, args.repeats):.0f} |", flush=True)


if __name__ == "__main__":
    main()
