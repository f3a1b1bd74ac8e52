#!/usr/bin/python3
"""Exports torchvision's ResNet-50 to an ONNX file that OpenCV 4.6's DNN module reads.

    /usr/bin/python3 tools/export_resnet50.py --weights resnet50.pth --out resnet50.onnx
    /usr/bin/python3 tools/export_resnet50.py --random-seed 1 --out resnet50.onnx   # tests

--weights takes a state_dict saved by torch.save (torchvision's ImageNet file
resnet50-0676ba61.pth or your own). Without it the weights are random, and the BatchNorm
statistics are made non-degenerate on purpose: with torchvision's fresh statistics (mean 0,
var 1, weight 1, bias 0) every folded BatchNorm bias is the same constant, torch's exporter
shares them through Identity nodes, and OpenCV 4.6's ONNX importer rejects those ("Node
[Identity@ai.onnx] parse error").

Prints one JSON object: the file, the input size and the layer names aben uses, as OpenCV
names them (docs/architecture.md, "Vision"):
  crops and scene: onnx_node!/layer4/layer4.0/relu_1/Relu, 512 x 7 x 7 at 224 x 224 (the
  paper's "7x7x512"); the crops are average-pooled to 512-d by aben.
"""
import argparse
import json
import sys

# The layers aben reads, as torch 1.13 names the ONNX nodes and OpenCV 4.6 names its layers
# ("onnx_node!" + node name). layer4.0 applies its ReLU three times; relu_1 follows the stride-2
# 3x3 convolution, so its map is 512 x 7 x 7 at 224 input.
LAYERS = {
    "paper": ("/layer4/layer4.0/relu_1/Relu", 512, 7),
    "layer3": ("/layer3/layer3.5/relu_2/Relu", 1024, 14),
    "layer4": ("/layer4/layer4.2/relu_2/Relu", 2048, 7),
}
OPENCV_PREFIX = "onnx_node!"


def make_model(weights, seed):
    """torchvision's ResNet-50 in eval mode: `weights` (a state_dict file) or random ones from `seed`."""
    import torch
    import torchvision

    torch.manual_seed(seed)  # torchvision initialises from the global generator
    model = torchvision.models.resnet50(weights=None)
    if weights:
        try:
            state = torch.load(weights, map_location="cpu")
        except Exception as e:  # not a torch file at all
            sys.exit(f"export_resnet50: {weights}: cannot be read by torch.load: {e}")
        if not isinstance(state, dict):
            sys.exit(f"export_resnet50: {weights}: holds a {type(state).__name__}, not a state_dict")
        if "state_dict" in state:
            state = state["state_dict"]
        # Saved from nn.DataParallel: every key starts with "module.".
        state = {k[len("module."):] if k.startswith("module.") else k: v for k, v in state.items()}
        try:
            missing, unexpected = model.load_state_dict(state, strict=False)
        except RuntimeError as e:  # a tensor of the wrong shape
            sys.exit(f"export_resnet50: {weights}: not a torchvision ResNet-50 state_dict: {e}")
        if missing or unexpected:
            sys.exit(f"export_resnet50: {weights}: not a torchvision ResNet-50 state_dict "
                     f"(missing {len(missing)} keys, e.g. {missing[:3]}; unexpected {len(unexpected)}, "
                     f"e.g. {unexpected[:3]})")
    else:
        generator = torch.Generator().manual_seed(seed)
        with torch.no_grad():
            for m in model.modules():
                if isinstance(m, torch.nn.BatchNorm2d):
                    c = m.num_features
                    m.running_mean.copy_(0.1 * torch.randn(c, generator=generator))
                    m.running_var.copy_(0.5 + torch.rand(c, generator=generator))
                    m.weight.copy_(0.5 + 0.5 * torch.rand(c, generator=generator))
                    m.bias.copy_(0.1 * torch.randn(c, generator=generator))
    return model.eval()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="ONNX file to write")
    ap.add_argument("--weights", help="torchvision ResNet-50 state_dict (.pth); default: random weights")
    ap.add_argument("--random-seed", type=int, default=0, help="seed of the random weights")
    ap.add_argument("--size", type=int, default=224, help="input size (square) of the exported graph")
    args = ap.parse_args()

    import torch

    model = make_model(args.weights, args.random_seed)
    dummy = torch.zeros(1, 3, args.size, args.size)
    # A dynamic batch axis: aben feeds crops in batches. Opset 11 is what OpenCV 4.6 covers best.
    torch.onnx.export(model, dummy, args.out, opset_version=11, input_names=["input"], output_names=["logits"],
                      dynamic_axes={"input": {0: "batch"}, "logits": {0: "batch"}}, do_constant_folding=True)
    layers = {k: {"layer": OPENCV_PREFIX + name, "onnx_node": name, "channels": c,
                  "map": [m * args.size // 224] * 2} for k, (name, c, m) in LAYERS.items()}
    print(json.dumps({"out": args.out, "size": args.size, "weights": args.weights or f"random (seed {args.random_seed})",
                      "crops": layers["paper"]["layer"], "scene": layers["paper"]["layer"], "layers": layers},
                     indent=2))


if __name__ == "__main__":
    main()
