#!/usr/bin/python3
"""Opens a tessera dataset the way robomimic does (h5py, SWMR read, env_args via json.loads, demos
sorted by index, masks as byte strings) and checks every key, dtype, shape and attribute.

usage: /usr/bin/python3 robomimic_layout_check.py DATASET.hdf5   (exit 0: the file is valid)
       /usr/bin/python3 robomimic_layout_check.py --self-test DATASET.hdf5
The self-test also damages copies of the (valid) file and requires each damage to be caught.
Run it with Debian's /usr/bin/python3, which has python3-h5py and python3-numpy.
"""
import json
import os
import shutil
import sys
import tempfile

import h5py
import numpy as np

LOW_DIM = {  # obs key -> (dtype, trailing shape; None: shared by all demos)
    "robot0_eef_pos": (np.float64, (3,)),
    "robot0_eef_quat": (np.float64, (4,)),
    "robot0_gripper_qpos": (np.float64, (2,)),
    "object": (np.float64, None),
}
IMAGES = ("agentview_image", "robot0_eye_in_hand_image")


class Checker:
    def __init__(self, path):
        self.path = path
        self.problems = []

    def expect(self, ok, key, message):
        if not ok:
            self.problems.append(f"{self.path}: {key}: {message}")
        return ok

    def array(self, group, key, dtype, shape):
        """Reads group[key] fully, as robomimic's SequenceDataset caches it, and checks it."""
        full = f"{group.name.lstrip('/')}/{key}"
        if not self.expect(key in group, full, "missing"):
            return None
        value = group[key][()]
        self.expect(value.dtype == np.dtype(dtype), full, f"expected {np.dtype(dtype)}, found {value.dtype}")
        self.expect(value.shape == shape, full, f"expected shape {shape}, found {value.shape}")
        return value


def string_attr(value):
    return value.decode("utf-8") if isinstance(value, bytes) else value


def check(path):
    c = Checker(path)
    # SequenceDataset.hdf5_file opens this way.
    f = h5py.File(path, "r", swmr=True, libver="latest")
    data = f["data"]
    env_meta = json.loads(data.attrs["env_args"])  # FileUtils.get_env_metadata_from_dataset
    c.expect(isinstance(env_meta, dict), "data", "env_args is not a JSON object")
    for k in ("env_name", "type", "env_kwargs"):
        c.expect(k in env_meta, "data", f"env_args lacks '{k}' (robomimic's env_meta keys)")
    c.expect(int(data.attrs["format_version"]) == 1, "data", "format_version is not 1")
    c.expect(isinstance(string_attr(data.attrs["key"]), str), "data", "key is not a string")

    demos = list(data.keys())
    c.expect(all(k.startswith("demo_") for k in demos), "data", f"members other than demo_N: {demos}")
    demos = [demos[i] for i in np.argsort([int(k[5:]) for k in demos])]  # load_demo_info's order

    total = attempts = 0
    shared = {}
    for name in demos:
        g = data[name]
        T = int(g.attrs["num_samples"])
        c.expect(T >= 1, name, "num_samples < 1")
        total += T
        actions = c.array(g, "actions", np.float32, (T, 7))  # shape_meta ac_dim = actions.shape[1]
        if actions is not None:
            c.expect(np.all(np.isfinite(actions)), f"data/{name}/actions", "non-finite values")
            c.expect(np.all(np.abs(actions) <= 1.0), f"data/{name}/actions",
                     f"values outside [-1, 1] (max |a| = {np.abs(actions).max()})")
        rewards = c.array(g, "rewards", np.float64, (T,))
        if rewards is not None:
            c.expect(np.all(np.isfinite(rewards)), f"data/{name}/rewards", "non-finite values")
        dones = c.array(g, "dones", np.int64, (T,))
        if dones is not None:
            c.expect(set(np.unique(dones)) <= {0, 1}, f"data/{name}/dones", "values other than 0 and 1")
            c.expect(dones[-1] == 1, f"data/{name}/dones", "the last step is not done")
        shared.setdefault("states", g["states"].shape[1:] if "states" in g else None)
        c.array(g, "states", np.float64, (T,) + tuple(shared["states"] or ()))
        obs = g["obs"]
        for key, (dtype, trailing) in LOW_DIM.items():
            if trailing is None:
                shared.setdefault(key, obs[key].shape[1:] if key in obs else None)
                trailing = shared[key] or ()
            value = c.array(obs, key, dtype, (T,) + tuple(trailing))
            if value is not None:
                c.expect(np.all(np.isfinite(value)), f"data/{name}/obs/{key}", "non-finite values")
            if key == "robot0_eef_quat" and value is not None:
                norms = np.linalg.norm(value, axis=1)
                c.expect(np.allclose(norms, 1.0, atol=1e-4), f"data/{name}/obs/{key}", "not unit quaternions")
        if "agentview_image" in obs or "images" in shared:
            shared.setdefault("images", obs["agentview_image"].shape[1:] if "agentview_image" in obs else None)
            for key in IMAGES:
                c.array(obs, key, np.uint8, (T,) + tuple(shared["images"] or ()))
            c.expect(shared["images"] is not None and len(shared["images"]) == 3 and shared["images"][2] == 3,
                     f"data/{name}/obs/agentview_image", "images are not (T, H, W, 3)")
        # tessera's per-demo attributes
        factors = [string_attr(x) for x in g.attrs["factors"]]
        levels = [string_attr(x) for x in g.attrs["tuple"]]
        c.expect(len(factors) == len(levels), f"data/{name}", "factors and tuple differ in length")
        c.expect(len(string_attr(g.attrs["task"])) > 0, f"data/{name}", "empty task name")
        c.expect(int(g.attrs["seed"]) >= 0, f"data/{name}", "seed is negative")
        demo_attempts = int(g.attrs["attempts"])
        c.expect(demo_attempts >= 1, f"data/{name}", "attempts < 1")
        attempts += demo_attempts

    c.expect(int(data.attrs["total"]) == total, "data", f"total {int(data.attrs['total'])} != sum of num_samples {total}")
    c.expect(int(data.attrs["attempts"]) >= attempts, "data", "attempts below the demos' own")

    # SequenceDataset(filter_by_attribute="train" / "valid")
    masks = {}
    for key in ("train", "valid"):
        if not c.expect(f"mask/{key}" in f, f"mask/{key}", "missing"):
            continue
        raw = np.array(f[f"mask/{key}"][:])
        c.expect(raw.dtype.kind == "S", f"mask/{key}", f"expected byte strings, found {raw.dtype}")
        masks[key] = [elem.decode("utf-8") for elem in raw]
        for demo in masks[key]:
            c.expect(demo in data, f"mask/{key}", f"names {demo}, which is not in data")
    if len(masks) == 2:
        train, valid = set(masks["train"]), set(masks["valid"])
        c.expect(not (train & valid), "mask", f"demos in both train and valid: {sorted(train & valid)}")
        c.expect(train | valid == set(demos), "mask", "train and valid do not cover every demo")
    f.close()
    return c.problems, len(demos), total


def problems_of(path):
    try:
        return check(path)
    except (KeyError, OSError, ValueError) as e:  # a missing key or an unreadable file
        return [f"{path}: {e}"], 0, 0


def self_test(path):
    """Each damage, applied with h5py to a copy, must be reported."""
    def set_action(f):
        a = f["data/demo_0/actions"]
        a[0, 0] = 1.5

    def float_dones(f):
        d = f["data/demo_1/dones"][()]
        del f["data/demo_1/dones"]
        f["data/demo_1/dones"] = d.astype(np.float64)

    def bad_num_samples(f):
        f["data/demo_0"].attrs["num_samples"] = int(f["data/demo_0"].attrs["num_samples"]) + 1

    def drop_mask(f):
        del f["mask/valid"]

    def drop_key(f):
        del f["data/demo_2/obs/object"]

    def unicode_mask(f):
        names = [x.decode() for x in f["mask/train"][:]]
        del f["mask/train"]
        f.create_dataset("mask/train", data=names, dtype=h5py.string_dtype())

    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        for damage in (set_action, float_dones, bad_num_samples, drop_mask, drop_key, unicode_mask):
            copy = os.path.join(tmp, damage.__name__ + ".hdf5")
            shutil.copy(path, copy)
            with h5py.File(copy, "r+") as f:
                damage(f)
            problems, _, _ = problems_of(copy)
            if problems:
                print(f"self-test {damage.__name__}: caught: {problems[0]}")
            else:
                failures.append(damage.__name__)
    for name in failures:
        print(f"self-test {name}: NOT caught", file=sys.stderr)
    return not failures


def main():
    args = sys.argv[1:]
    testing = args[:1] == ["--self-test"]
    if testing:
        args = args[1:]
    if len(args) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    problems, demos, total = problems_of(args[0])
    for p in problems:
        print(p, file=sys.stderr)
    if problems:
        return 1
    print(f"{args[0]}: robomimic layout OK ({demos} demos, {total} samples)")
    if testing and not self_test(args[0]):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
