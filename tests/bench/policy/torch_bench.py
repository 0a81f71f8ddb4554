"""Times the PyTorch reference of tessera's policy (tests/policy/torch_policy.py, the identical
network) the way policy_bench times tessera: training samples/s at batch 64 and 256 (AdamW,
gradient clipping) and the latency of one 16-step chunk with 10 Euler steps at batch 1 and 64.
Usage: /usr/bin/python3 torch_bench.py <threads>. Same output lines as policy_bench (no GFLOP/s column: '-')."""
import os
import sys
import time

import torch

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "policy"))
import torch_policy as tp  # noqa: E402

# Must match tests/bench/policy/bench_config.hpp.
CFG = tp.Config(obs_tokens=12, obs_dim=8, levels=[4, 4, 4, 4], width=128, heads=4, qformer_layers=2, head_layers=4,
                mlp_ratio=4)


def make_params(c):
    g = torch.Generator().manual_seed(0)
    P = {}
    for name, r, k in tp.param_shapes(c):
        shape = (r,) if k == 1 else (r, k)
        P[name] = (0.05 * torch.randn(shape, generator=g)).requires_grad_(True)
    return P


def batch(c, B, g):
    obs = torch.randn(B, c.obs_tokens, c.obs_dim, generator=g)
    proprio = torch.randn(B, c.proprio_dim, generator=g)
    instr = torch.randint(0, 4, (B, len(c.levels)), generator=g)
    actions = torch.rand(B, c.chunk, c.action_dim, generator=g) * 2 - 1
    return obs, proprio, instr, actions


def train_rate(c, B, steps):
    P = make_params(c)
    opt = torch.optim.AdamW(P.values(), lr=3e-4, weight_decay=1e-4)
    g = torch.Generator().manual_seed(1)
    data = [batch(c, B, g) for _ in range(4)]
    start = cpu = None
    for s in range(steps + 3):
        if s == 3:
            start, cpu = time.perf_counter(), time.process_time()
        obs, proprio, instr, actions = data[s % len(data)]
        noise = torch.randn(actions.shape, generator=g)
        t = torch.rand(B, generator=g)
        opt.zero_grad(set_to_none=True)
        loss = tp.flow_loss(P, c, obs, proprio, instr, actions, noise, t)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(P.values(), 1.0)
        opt.step()
    return B * steps / (time.perf_counter() - start), B * steps / (time.process_time() - cpu)


@torch.no_grad()
def chunk_ms(c, B, reps):
    P = make_params(c)
    g = torch.Generator().manual_seed(2)
    obs, proprio, instr, _ = batch(c, B, g)
    times, cpus = [], []
    for r in range(reps + 1):
        t0, c0 = time.perf_counter(), time.process_time()
        cond = tp.condition(P, c, obs, proprio, instr)
        x = torch.randn(B, c.chunk, c.action_dim, generator=g)
        for k in range(10):
            x = x + 0.1 * tp.velocity(P, c, cond, x, torch.full((B,), k * 0.1))
        if r >= 1:
            times.append((time.perf_counter() - t0) * 1e3)
            cpus.append((time.process_time() - c0) * 1e3)
    times.sort()
    cpus.sort()
    return times[len(times) // 2], cpus[len(cpus) // 2]


def main():
    threads = int(sys.argv[1]) if len(sys.argv) > 1 else 1
    torch.set_num_threads(threads)
    print("# pytorch %s, %d threads, BLAS config: %s" % (torch.__version__, threads,
          " ".join(l.strip() for l in torch.__config__.show().splitlines() if "BLAS" in l)[:120]))
    for B in (64, 256):
        wall, cpu = train_rate(CFG, B, 32 if B == 64 else 8)
        print("train %d %d %.1f - %.1f" % (B, threads, wall, cpu), flush=True)
    for B in (1, 64):
        wall, cpu = chunk_ms(CFG, B, 30 if B == 1 else 3)
        print("chunk %d %d %.3f - %.3f" % (B, threads, wall, cpu), flush=True)


if __name__ == "__main__":
    main()
