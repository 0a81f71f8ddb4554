"""The pose encoder exported by policy_export_ref (<dir>/pose) in PyTorch float64: torch.nn.functional
conv2d layers in place of tessera's im2col and Linear, its output and every gradient compared."""
import os

import torch
import torch.nn.functional as F

TOL = 1e-9


def load(d, name):
    with open(os.path.join(d, name), "rb") as f:
        return torch.frombuffer(bytearray(f.read()), dtype=torch.float64)


def compare_tensor(name, g_tess, g_ref, tol):
    """Prints one tensor's largest relative difference; returns it and whether it failed."""
    r, k = g_ref.shape
    scale = g_ref.abs().max().item()
    rel = (g_tess - g_ref).abs().max().item() / max(scale, 1e-30)
    failed = not (rel < tol and scale > 0)
    print("%-28s %4dx%-4d max|g| %.3e  max rel diff %.2e%s" % (name, r, k, scale, rel, "   <-- FAIL" if failed else ""))
    return rel, failed


def soft_argmax(a):
    """(B, K, H, W) maps -> (B, 2K): each channel's expected x, then y, in [-1, 1]."""
    B, K, H, W = a.shape
    p = torch.softmax(a.reshape(B, K, H * W), dim=2).reshape(B, K, H, W)
    xs = torch.linspace(-1, 1, W, dtype=a.dtype) if W > 1 else torch.zeros(1, dtype=a.dtype)
    ys = torch.linspace(-1, 1, H, dtype=a.dtype) if H > 1 else torch.zeros(1, dtype=a.dtype)
    return torch.cat([(p.sum(2) * xs).sum(2), (p.sum(3) * ys).sum(2)], dim=1)


def check(d):
    meta, layout = {}, []
    for line in open(os.path.join(d, "meta.txt")):
        key, *rest = line.split()
        if key == "param":
            layout.append((rest[0], int(rest[1]), int(rest[2]), int(rest[3])))
        else:
            meta[key] = [int(v) for v in rest]
    H, W, C1, C, hidden, targets = meta["config"]
    B = meta["batch"][0]
    values = load(d, "params.bin")
    P = {}
    for name, r, k, off in layout:  # column-major (rows, cols) in tessera
        P[name] = values[off:off + r * k].reshape(k, r).t().clone().requires_grad_(True)
    images = load(d, "images.bin").reshape(2, B, H, W, 3).permute(0, 1, 4, 2, 3) / 255.0 - 0.5
    flat = []
    for cam in range(2):
        pre = "pose.camera%d." % cam
        x = images[cam]
        # tessera's conv inputs are ordered (dy, dx, channel): the weight's (out, kh, kw, in) layout.
        w1 = P[pre + "conv1.weight"].reshape(C1, 3, 3, 3).permute(0, 3, 1, 2)
        x = F.relu(F.conv2d(x, w1, P[pre + "conv1.bias"][:, 0], stride=2, padding=1))
        maps = []
        for conv, cin in (("conv2", C1), ("conv3", C)):
            w = P[pre + conv + ".weight"].reshape(C, 3, 3, cin).permute(0, 3, 1, 2)
            x = F.relu(F.conv2d(x, w, P[pre + conv + ".bias"][:, 0], stride=2, padding=1))
            maps.append(x)
        flat.append(maps[1].permute(0, 2, 3, 1).reshape(B, -1))  # pixel-major, channels inside
        flat.append(soft_argmax(maps[0]))
    z = torch.cat(flat, dim=1)
    h = F.relu(z @ P["pose.fc1.weight"].t() + P["pose.fc1.bias"][:, 0])
    out = h @ P["pose.fc2.weight"].t() + P["pose.fc2.bias"][:, 0]
    R = load(d, "r.bin").reshape(B, targets)
    (out * R).sum().backward()
    worst = (out - load(d, "out.bin").reshape(B, targets)).abs().max().item() / out.abs().max().item()
    print("pose encoder output: max rel diff %.2e" % worst)
    grads, failed = load(d, "grads.bin"), 0
    for name, r, k, off in layout:
        rel, bad = compare_tensor(name, grads[off:off + r * k].reshape(k, r).t(), P[name].grad, TOL)
        worst = max(worst, rel)
        failed += bad
    return failed == 0 and worst < TOL
