"""Recomputes, in PyTorch float64, the loss and every gradient of the batch exported by
policy_export_ref, and compares them with tessera's, tensor by tensor.
Usage: /usr/bin/python3 torch_reference.py <dir>   (exit 77 when torch is missing: test skipped)"""
import os
import sys

try:
    import torch
except ImportError as e:
    print("SKIP: /usr/bin/python3 cannot import torch (%s); install python3-torch" % e)
    sys.exit(77)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import torch_policy as tp  # noqa: E402
import torch_pose_reference  # noqa: E402

TOL = 1e-5


def load(d, name):
    with open(os.path.join(d, name), "rb") as f:
        return torch.frombuffer(bytearray(f.read()), dtype=torch.float64)


def main(d):
    meta = {}
    layout = []
    for line in open(os.path.join(d, "meta.txt")):
        key, *rest = line.split()
        if key == "param":
            layout.append((rest[0], int(rest[1]), int(rest[2])))
        else:
            meta[key] = rest
    cfgv = [int(v) for v in meta["config"]]
    c = tp.Config(obs_tokens=cfgv[0], obs_dim=cfgv[1], levels=[int(v) for v in meta["levels"]], proprio_dim=cfgv[2],
                  action_dim=cfgv[3], chunk=cfgv[4], width=cfgv[5], heads=cfgv[6], qformer_layers=cfgv[7],
                  head_layers=cfgv[8], mlp_ratio=cfgv[9])
    want_layout = tp.param_shapes(c)
    if layout != want_layout:
        for a, b in zip(layout, want_layout):
            if a != b:
                print("FAIL: parameter layout differs: tessera %s, reference %s" % (a, b))
                return 1
        print("FAIL: parameter count differs: tessera %d, reference %d" % (len(layout), len(want_layout)))
        return 1
    B = int(meta["batch"][0])
    ints = {line.split()[0]: [int(v) for v in line.split()[1:]] for line in open(os.path.join(d, "ints.txt"))}
    P = tp.unflatten(c, load(d, "params.bin"))
    for p in P.values():
        p.requires_grad_(True)
    obs = load(d, "obs.bin").reshape(B, c.obs_tokens, c.obs_dim).requires_grad_(True)
    proprio = load(d, "proprio.bin").reshape(B, c.proprio_dim)
    actions = load(d, "actions.bin").reshape(B, c.chunk, c.action_dim)
    noise = load(d, "noise.bin").reshape(B, c.chunk, c.action_dim)
    t = load(d, "t.bin")
    mask = torch.tensor(ints["mask"], dtype=torch.bool).reshape(B, c.obs_tokens)
    instruction = torch.tensor(ints["instruction"]).reshape(B, len(c.levels))

    loss = tp.flow_loss(P, c, obs, proprio, instruction, actions, noise, t, mask)
    loss.backward()
    tess_loss = float(meta["loss"][0])
    worst = abs(loss.item() - tess_loss) / abs(loss.item())
    print("loss: torch %.15g tessera %.15g rel diff %.2e" % (loss.item(), tess_loss, worst))
    grads = load(d, "grads.bin")
    off, failed = 0, 0
    for name, r, k in want_layout:
        rel, bad = torch_pose_reference.compare_tensor(name, grads[off:off + r * k].reshape(k, r).t(),
                                                       P[name].grad.reshape(r, k), TOL)
        off += r * k
        worst = max(worst, rel)
        failed += bad
    # The gradient with respect to the observation tokens, which a pose encoder trained with the
    # policy receives.
    rel, bad = torch_pose_reference.compare_tensor("obs (input)", load(d, "obs_grad.bin").reshape(B * c.obs_tokens, c.obs_dim),
                                                   obs.grad.reshape(B * c.obs_tokens, c.obs_dim), TOL)
    worst = max(worst, rel)
    failed += bad
    print("largest relative difference %.2e over %d tensors and the input (tolerance %.0e)" % (worst, len(want_layout), TOL))
    if failed or abs(loss.item() - tess_loss) > TOL * abs(loss.item()):
        print("FAIL: %d tensors differ" % failed)
        return 1
    if not torch_pose_reference.check(os.path.join(d, "pose")):
        print("FAIL: the pose encoder differs")
        return 1
    print("PASS")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
