#!/usr/bin/python3
"""The speed comparison's PyTorch side: DSP's diffusion policy, as dspbench trains it, in PyTorch.

The same network and step as benchmark/micro.cpp times (diffusion/pearce_network.cpp,
diffusion/diffusion_model.cpp), written with stock PyTorch modules so that its time is what a PyTorch
user of this policy gets on the CPU:

  condition   obs (O) -> Linear(O, 128) -> LeakyReLU -> Linear(128, 128)
  action emb  x (A)   -> Linear(A, 128) -> LeakyReLU -> Linear(128, 128)
  time emb    t       -> 64 cosines and 64 sines of t * 10000^(-k/64)
  trunk       [action emb, time emb, condition] -> 3 blocks Linear -> GroupNorm(8) -> GELU (512 wide);
              blocks 2 and 3 see [h / 1.414, x, t] and add h / 1.414; the head Linear(512 + A + 1, A)
              sees [h3, x, t]
  loss        epsilon-prediction MSE on the VP-SDE with a linear schedule (beta 0.1 -> 20, t in [1e-3, 1])
  optimiser   AdamW(lr 2e-4, weight decay 1e-5)

and times, at batch B (medians over --steps after --warmup, in ms):

  stage1_ms   one training step
  sample5_ms  one 5-step DDPM sampling pass (the online filter runs one per stage-2 batch)
  stage2_ms   a sampling pass, each sample's squared error to the batch's actions, the mean of
              those errors as the threshold, and a training step on the samples at or below it

--precision bf16 runs the network's forward passes (training and sampling) under
torch.autocast("cpu", dtype=torch.bfloat16), PyTorch's CPU mixed precision: its Linear layers take
bf16 operands, the parameters, gradients and AdamW stay fp32 -- the counterpart of dspbench's
profile precision = "bf16" (nn/gemm.hpp); compare with dspbench_micro's *Bf16 cases. Whether the
installed PyTorch's bf16 matrix products use AVX-512 BF16 depends on its build (oneDNN); the JSON
says which precision ran.

Prints one JSON object. scripts/micro_compare.py runs it with the environment that makes Debian's
PyTorch fast on an AVX-512 machine; by hand:

  OPENBLAS_NUM_THREADS=1 OPENBLAS_CORETYPE=SkylakeX ATEN_CPU_CAPABILITY=avx512 OMP_WAIT_POLICY=passive \\
    GLIBC_TUNABLES=glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=268435456 \\
    scripts/torch_dsp_step.py --threads 1 --obs 19 --act 5

Needs python3-torch and libopenblas0-pthread (with the reference BLAS PyTorch is far slower).
OPENBLAS_NUM_THREADS must match --threads: torch.set_num_threads does not size OpenBLAS's pool.
"""
import argparse
import contextlib
import json
import statistics
import time

import torch
from torch import nn

EMB = 128
HIDDEN = 512
BETA_MIN, BETA_MAX, T_MIN = 0.1, 20.0, 1e-3
SKIP = 1.414  # dspbench divides by this literal too, not by sqrt(2)


def vp_alpha_sigma(t):
    """alpha(t), sigma(t) of the linear VP schedule, alpha^2 + sigma^2 = 1."""
    log_alpha = -0.25 * (BETA_MAX - BETA_MIN) * t * t - 0.5 * BETA_MIN * t
    alpha = torch.exp(log_alpha)
    return alpha, torch.sqrt(1.0 - alpha * alpha)


class TimeEmbedding(nn.Module):
    def __init__(self):
        super().__init__()
        half = EMB // 2
        self.register_buffer("freq", torch.pow(torch.tensor(1e-4), torch.arange(half, dtype=torch.float32) / half))

    def forward(self, t):
        angle = torch.outer(t, self.freq)
        return torch.cat((torch.cos(angle), torch.sin(angle)), dim=1)


def two_layer(n_in):
    return nn.Sequential(nn.Linear(n_in, EMB), nn.LeakyReLU(), nn.Linear(EMB, EMB))


def trunk_block(n_in):
    return nn.Sequential(nn.Linear(n_in, HIDDEN), nn.GroupNorm(8, HIDDEN), nn.GELU())


class DenoiserNet(nn.Module):
    def __init__(self, obs_dim, act_dim):
        super().__init__()
        self.condition = two_layer(obs_dim)
        self.embed_action = two_layer(act_dim)
        self.embed_time = TimeEmbedding()
        side = act_dim + 1  # x and t re-enter every later layer
        self.blocks = nn.ModuleList([trunk_block(3 * EMB), trunk_block(HIDDEN + side), trunk_block(HIDDEN + side)])
        self.head = nn.Linear(HIDDEN + side, act_dim)

    def forward(self, x, t, cond):
        side = torch.cat((x, t.unsqueeze(1)), dim=1)
        h = self.blocks[0](torch.cat((self.embed_action(x), self.embed_time(t), cond), dim=1))
        for block in self.blocks[1:]:
            scaled = h / SKIP
            h = block(torch.cat((scaled, side), dim=1)) + scaled
        return self.head(torch.cat((h, side), dim=1))


class Bench:
    def __init__(self, batch, obs_dim, act_dim, precision="fp32"):
        self.batch, self.act_dim = batch, act_dim
        self.precision = precision
        self.net = DenoiserNet(obs_dim, act_dim)
        self.opt = torch.optim.AdamW(self.net.parameters(), lr=2e-4, weight_decay=1e-5)
        self.obs = torch.randn(batch, obs_dim)
        self.actions = torch.rand(batch, act_dim) * 2.0 - 1.0
        grid = torch.linspace(T_MIN, 1.0, 6)
        self.grid = grid
        self.grid_alpha, self.grid_sigma = vp_alpha_sigma(grid)

    def mixed(self):
        """bf16 autocast around the network's forward passes, or nothing (fp32)."""
        if self.precision == "bf16":
            return torch.autocast("cpu", dtype=torch.bfloat16)
        return contextlib.nullcontext()

    def train_step(self, keep=None):
        t = T_MIN + (1.0 - T_MIN) * torch.rand(self.batch)
        alpha, sigma = vp_alpha_sigma(t)
        noise = torch.randn(self.batch, self.act_dim)
        noisy = alpha.unsqueeze(1) * self.actions + sigma.unsqueeze(1) * noise
        with self.mixed():
            predicted = self.net(noisy, t, self.net.condition(self.obs))
        # The loss in fp32, as dspbench computes it.
        per_sample = (predicted.float() - noise).pow(2).mean(dim=1)
        if keep is None:
            loss = per_sample.mean()
        else:
            loss = (per_sample * keep).sum() / keep.sum().clamp(min=1.0)
        self.opt.zero_grad(set_to_none=True)
        loss.backward()
        self.opt.step()

    @torch.inference_mode()
    def sample5(self):
        a, s = self.grid_alpha, self.grid_sigma
        with self.mixed():
            cond = self.net.condition(self.obs)
        x = torch.randn(self.batch, self.act_dim)
        for i in range(5, 0, -1):
            with self.mixed():
                eps = self.net(x, torch.full((self.batch,), float(self.grid[i])), cond).float()
            # keep the implied x0 inside [-1, 1]
            eps = torch.maximum(torch.minimum(eps, (x + a[i]) / s[i]), (x - a[i]) / s[i])
            step_std = s[i - 1] / s[i] * torch.sqrt(1.0 - (a[i] / a[i - 1]) ** 2)
            x = a[i - 1] / a[i] * (x - s[i] * eps) + torch.sqrt(s[i - 1] ** 2 - step_std ** 2 + 1e-8) * eps
            if i > 1:
                x = x + step_std * torch.randn_like(x)
        return x.clamp(-1.0, 1.0)

    def stage2_step(self):
        errors = (self.sample5() - self.actions).pow(2).sum(dim=1)
        self.train_step(keep=(errors <= errors.mean()).to(torch.float32))


def median_ms(step, warmup, steps):
    for _ in range(warmup):
        step()
    times = []
    for _ in range(steps):
        start = time.perf_counter()
        step()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--obs", type=int, default=19)
    parser.add_argument("--act", type=int, default=5)
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--warmup", type=int, default=20)
    parser.add_argument("--precision", choices=("fp32", "bf16"), default="fp32",
                        help="bf16: the forward passes under torch.autocast('cpu', dtype=torch.bfloat16)")
    args = parser.parse_args()
    if min(args.threads, args.batch, args.obs, args.act, args.steps) < 1 or args.warmup < 0:
        parser.error("--threads, --batch, --obs, --act and --steps must be positive, --warmup not negative")
    torch.set_num_threads(args.threads)
    torch.set_num_interop_threads(1)
    torch.manual_seed(0)
    bench = Bench(args.batch, args.obs, args.act, args.precision)
    result = {"torch": torch.__version__, "precision": args.precision, "threads": args.threads,
              "batch": args.batch, "obs": args.obs,
              "act": args.act, "params": sum(p.numel() for p in bench.net.parameters())}
    result["stage1_ms"] = median_ms(bench.train_step, args.warmup, args.steps)
    result["sample5_ms"] = median_ms(bench.sample5, args.warmup, args.steps)
    result["stage2_ms"] = median_ms(bench.stage2_step, args.warmup, args.steps)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
