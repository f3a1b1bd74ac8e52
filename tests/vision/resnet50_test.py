#!/usr/bin/python3
"""ResNet-50 through OpenCV DNN, checked against torchvision, then trained on and served.

    resnet50_test.py --bin build/bin --work DIR export     # the ONNX file and a small data set
    resnet50_test.py --bin build/bin --work DIR features   # aben-features == torchvision
    resnet50_test.py --bin build/bin --work DIR pipeline   # aben-train, then pipeline.sh on it

Exits 77 (CTest's skip) with the reason when python3-torch, python3-torchvision or
python3-opencv is missing. The ONNX file has random weights with non-degenerate BatchNorm
(tools/export_resnet50.py), so every layer carries signal.
"""
import argparse
import json
import os
import pathlib
import shutil
import struct
import subprocess
import sys

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools"))
SKIP = 77
SEED = 1
# What the feature-equality check allows: the largest absolute difference over a layer's crops
# and scene maps, relative to the layer's largest absolute value (issue 18).
RELATIVE_TOLERANCE = 1e-4


def need_modules():
    missing = []
    for name, package in (("torch", "python3-torch"), ("torchvision", "python3-torchvision"),
                          ("cv2", "python3-opencv"), ("numpy", "python3-numpy")):
        try:
            __import__(name)
        except ImportError:
            missing.append(package)
    if missing:
        print(f"SKIP: the ResNet-50 check needs {' '.join(missing)} (apt-get install -y {' '.join(missing)}; "
              "launch_scripts/run_tests.sh installs them)")
        sys.exit(SKIP)


def run(cmd, **kw):
    print("+", " ".join(str(c) for c in cmd), flush=True)
    r = subprocess.run([str(c) for c in cmd], text=True, capture_output=True, **kw)
    if r.returncode != 0:
        sys.exit(f"FAIL: {cmd[0]} exited {r.returncode}\nstdout:\n{r.stdout[-3000:]}\nstderr:\n{r.stderr[-3000:]}")
    return r


def export(args):
    work = pathlib.Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    import torch
    from export_resnet50 import make_model

    # The user's path: a state_dict file (here the seeded random weights, saved as nn.DataParallel
    # saves them, with "module." before every key).
    weights = work / "resnet50_weights.pth"
    torch.save({"module." + k: v for k, v in make_model(None, SEED).state_dict().items()}, weights)
    r = run([sys.executable, REPO / "tools/export_resnet50.py", "--weights", weights, "--out", work / "resnet50.onnx"])
    wrong = work / "not_resnet50.pth"
    torch.save({"fc.weight": torch.zeros(3, 3)}, wrong)
    bad = subprocess.run([sys.executable, str(REPO / "tools/export_resnet50.py"), "--weights", str(wrong),
                          "--out", str(work / "never.onnx")], text=True, capture_output=True)
    if bad.returncode == 0 or "not a torchvision ResNet-50 state_dict" not in bad.stderr:
        sys.exit(f"FAIL: a state_dict of another model was not refused clearly: {bad.stderr[-500:]}")
    (work / "export.json").write_text(r.stdout)
    data = work / "data"
    if not (data / "annotations.json").exists():
        run([pathlib.Path(args.bin) / "aben-sim", "--out", data, "--images", 12, "--seed", 11])
    info = json.loads(r.stdout)
    listed = run([pathlib.Path(args.bin) / "aben-features", "--backbone", work / "resnet50.onnx", "--list-layers"])
    names = set(listed.stdout.split())
    for key, layer in info["layers"].items():
        if layer["layer"] not in names:
            sys.exit(f"FAIL: export_resnet50.py names layer {layer['layer']} ({key}); OpenCV does not have it")
    print(f"export: {len(names)} OpenCV layers; the printed names exist")


def read_feature_cache(path):
    """The arrays of an aben feature cache: aben's container (common/nn/checkpoint.hpp) whose
    configuration is the cache's header JSON and whose tensors are target, source and scenes."""
    import numpy as np

    raw = pathlib.Path(path).read_bytes()
    if raw[:8] != b"ABENCKPT":
        sys.exit(f"FAIL: {path} is not an aben container")
    at = 32  # magic, u32 version, u32 flags, u64 payload size, u64 checksum

    def u64():
        nonlocal at
        (v,) = struct.unpack_from("<Q", raw, at)
        at += 8
        return v

    def text():
        nonlocal at
        n = u64()
        at += n
        return raw[at - n:at].decode()

    header = json.loads(text())
    if header.get("format") != "aben-feature-cache":
        sys.exit(f"FAIL: {path} is not an aben feature cache")
    for _ in range(u64()):  # vocabulary (empty)
        text()
    arrays = {}
    for _ in range(u64()):
        name = text()
        at += 1  # trainable flag
        rows, cols = u64(), u64()
        # Column-major (rows, cols): each column's rows floats are contiguous.
        arrays[name] = np.frombuffer(raw, dtype="<f4", offset=at, count=rows * cols).reshape(cols, rows)
        at += 4 * rows * cols
    h, w, images = header["scene_h"], header["scene_w"], len(header["image_ids"])
    scenes = arrays["scenes"].reshape(images, h, w, header["channels"]).transpose(0, 3, 1, 2)
    return header, arrays["target"], arrays["source"], scenes


def to_input(rgb, size):
    """aben's preprocessing (common/vision/preprocess.cpp): resize, ImageNet mean/std, RGB, NCHW."""
    import cv2
    import numpy as np

    if rgb.shape[1] != size or rgb.shape[0] != size:
        shrink = rgb.shape[1] >= 2 * size and rgb.shape[0] >= 2 * size
        rgb = cv2.resize(rgb, (size, size), interpolation=cv2.INTER_AREA if shrink else cv2.INTER_LINEAR)
    mean = np.array([0.485, 0.456, 0.406], dtype=np.float32)
    std = np.array([0.229, 0.224, 0.225], dtype=np.float32)
    scale = np.float32(1) / (np.float32(255) * std)
    x = rgb.astype(np.float32) * scale + (-mean / std)
    return x.transpose(2, 0, 1)


def box_to_rect(box, width, height):
    """common/vision/preprocess.cpp's box_to_rect: clamp to the image, then floor / ceil."""
    import math

    x, y, w, h = (float(v) for v in box)
    x0, y0 = min(max(x, 0.0), width), min(max(y, 0.0), height)
    x1, y1 = min(max(x + w, 0.0), width), min(max(y + h, 0.0), height)
    left = min(max(math.floor(x0), 0), width - 1)
    top = min(max(math.floor(y0), 0), height - 1)
    right = min(max(math.ceil(x1), left + 1), width)
    bottom = min(max(math.ceil(y1), top + 1), height)
    return left, top, right, bottom


def torch_layer(model, layer, batch):
    """The named layer's output, computed step by step in torch."""
    import torch

    with torch.no_grad():
        x = torch.from_numpy(batch)
        x = model.maxpool(model.relu(model.bn1(model.conv1(x))))
        x = model.layer3(model.layer2(model.layer1(x)))
        if layer == "layer3":
            return x.numpy()
        block = model.layer4[0]
        x = block.relu(block.bn1(block.conv1(x)))
        return block.relu(block.bn2(block.conv2(x))).numpy()  # relu_1


def features(args):
    import cv2
    import numpy as np
    from export_resnet50 import make_model

    work = pathlib.Path(args.work)
    info = json.loads((work / "export.json").read_text())
    model = make_model(None, SEED)
    annotations = json.loads((work / "data/annotations.json").read_text())
    samples = {s["id"]: s for s in annotations["samples"]}
    files = {im["id"]: im["file"] for im in annotations["images"]}
    failures = []
    for key in ("paper", "layer3"):
        layer = info["layers"][key]
        out = work / f"features_{key}.bin"
        run([pathlib.Path(args.bin) / "aben-features", "--data", work / "data", "--backbone", work / "resnet50.onnx",
             "--backbone-layer", layer["layer"], "--out", out, "--rebuild"])
        header, target, source, scenes = read_feature_cache(out)
        if list(scenes.shape[1:]) != [layer["channels"], *layer["map"]]:
            failures.append(f"{key}: scene maps {scenes.shape[1:]}, expected {layer['channels']} x {layer['map']}")
            continue
        rgb = {i: cv2.cvtColor(cv2.imread(str(work / "data" / files[i])), cv2.COLOR_BGR2RGB) for i in header["image_ids"]}
        want_scenes = torch_layer(model, key, np.stack([to_input(rgb[i], 224) for i in header["image_ids"]]))
        crops = []
        for sid in header["sample_ids"]:
            s = samples[sid]
            image = rgb[s["image"]]
            for box in (s["target_box"], s["source_box"]):
                left, top, right, bottom = box_to_rect(box, image.shape[1], image.shape[0])
                crops.append(to_input(np.ascontiguousarray(image[top:bottom, left:right]), 224))
        pooled = np.concatenate([torch_layer(model, key, np.stack(crops[i:i + 16])).mean(axis=(2, 3))
                                 for i in range(0, len(crops), 16)])
        want_target, want_source = pooled[0::2], pooled[1::2]
        scale = max(np.abs(want_scenes).max(), np.abs(pooled).max())
        worst = max(np.abs(scenes - want_scenes).max(), np.abs(target - want_target).max(),
                    np.abs(source - want_source).max())
        print(f"{key} ({layer['layer']}): {len(header['sample_ids'])} samples, {len(rgb)} scenes; "
              f"max |aben - torch| = {worst:.3g}, max |torch| = {scale:.3g}, relative {worst / scale:.3g}")
        if not worst <= RELATIVE_TOLERANCE * scale:
            failures.append(f"{key}: relative difference {worst / scale:.3g} > {RELATIVE_TOLERANCE}")
    if failures:
        sys.exit("FAIL: " + "; ".join(failures))


def pipeline(args):
    work = pathlib.Path(args.work)
    bin_dir = pathlib.Path(args.bin)
    info = json.loads((work / "export.json").read_text())
    layer = info["crops"]
    onnx = work / "resnet50.onnx"
    train_out = work / "train"
    for old in (train_out, work / "run"):  # a previous run's files would be counted
        shutil.rmtree(old, ignore_errors=True)
    run([bin_dir / "aben-train", "--data", work / "data", "--out", train_out, "--preset", "tiny", "--epochs", 1,
         "--backbone", onnx, "--backbone-layer", layer, "--max-val-samples", 4, "--no-progress"])
    model = train_out / "best.ckpt"
    # A model trained on the ResNet-50's features refuses the native backbone's.
    r = subprocess.run([str(bin_dir / "aben-train"), "--data", str(work / "data"), "--evaluate", str(model),
                        "--backbone", str(REPO / "models/backbone.ckpt"), "--scores", str(work / "wrong.json"),
                        "--predictions", str(work / "wrong.jsonl"), "--no-progress"],
                       text=True, capture_output=True)
    if r.returncode == 0 or "trained on features of backbone" not in r.stderr:
        sys.exit(f"FAIL: evaluating with the wrong backbone was not refused (exit {r.returncode}): {r.stderr[-500:]}")
    env = dict(os.environ, ABEN_SKIP_BUILD="1", ABEN_BUILD=str(bin_dir.parent), DATA=str(work / "data"),
               MODEL=str(model), BACKBONE=str(onnx), BACKBONE_LAYER=layer, OUT=str(work / "run"), VIZ_COUNT="1",
               SPLIT="test", BEAM="1")
    r = run(["bash", REPO / "launch_scripts/pipeline.sh"], env=env)
    print(r.stdout[-2000:])
    reports = list((work / "run").glob("*/report.json"))
    if len(reports) != 1:
        sys.exit(f"FAIL: expected one report.json under {work / 'run'}, found {len(reports)}")
    results = reports[0].parent / "results.jsonl"
    test_samples = sum(1 for s in json.loads((work / "data/annotations.json").read_text())["samples"]
                       if s["split"] == "test")
    scored = len(results.read_text().splitlines())
    if scored != test_samples:
        sys.exit(f"FAIL: {scored} results for {test_samples} test samples")
    if "METEOR" not in r.stdout or not list((work / "run/attention").glob("*.png")):
        sys.exit("FAIL: pipeline.sh printed no metric table or wrote no attention picture")
    print(f"pipeline: {scored} of {test_samples} test queries scored over DDS on ResNet-50 features")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("step", choices=["export", "features", "pipeline"])
    args = ap.parse_args()
    need_modules()
    {"export": export, "features": features, "pipeline": pipeline}[args.step](args)


if __name__ == "__main__":
    main()
