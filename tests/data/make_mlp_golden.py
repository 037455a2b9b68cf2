#!/usr/bin/env python3
"""Writes tests/data/mlp_golden.bin: a small MLP (9 -> 16 -> 16 -> 3, ReLU hidden, tanh output)
with random weights, a batch of inputs, and the outputs numpy computes for them, in the tensor
file format of core/tensor_file.h with the entry names of nn/mlp_file.h. An independent
implementation, run once (numpy only); the C++ tests load the committed file.

    /usr/bin/python3 tests/data/make_mlp_golden.py
"""
import os
import struct
import zlib

import numpy as np

SIZES = [9, 16, 16, 3]
BATCH = 5


def entry(name, dtype, shape, payload):
    codes = {"f32": 1, "f64": 2, "i64": 3, "u8": 4}
    out = struct.pack("<I", len(name)) + name.encode()
    out += struct.pack("<II", codes[dtype], len(shape))
    out += b"".join(struct.pack("<Q", d) for d in shape)
    return out + struct.pack("<Q", len(payload)) + payload


def main():
    rng = np.random.default_rng(20261212)
    entries = []
    layers = []
    for i in range(len(SIZES) - 1):
        fan_in, fan_out = SIZES[i], SIZES[i + 1]
        bound = 1.0 / np.sqrt(fan_in)
        W = rng.uniform(-bound, bound, (fan_out, fan_in)).astype(np.float32)
        b = rng.uniform(-bound, bound, fan_out).astype(np.float32)
        layers.append((W, b))
    entries.append(entry("mlp/sizes", "i64", [len(SIZES)], np.array(SIZES, "<i8").tobytes()))
    entries.append(entry("mlp/hidden_activation", "u8", [4], b"relu"))
    entries.append(entry("mlp/output_activation", "u8", [4], b"tanh"))
    for i, (W, b) in enumerate(layers):
        entries.append(entry(f"mlp/layer{i}/W", "f32", list(W.shape), W.astype("<f4").tobytes()))
        entries.append(entry(f"mlp/layer{i}/b", "f32", list(b.shape), b.astype("<f4").tobytes()))
    x = rng.uniform(-2, 2, (BATCH, SIZES[0])).astype(np.float32)
    # the forward pass in float64 from the float32 weights
    h = x.astype(np.float64)
    for i, (W, b) in enumerate(layers):
        h = h @ W.astype(np.float64).T + b.astype(np.float64)
        h = np.tanh(h) if i == len(layers) - 1 else np.maximum(h, 0.0)
    entries.append(entry("input", "f32", [BATCH, SIZES[0]], x.astype("<f4").tobytes()))
    entries.append(entry("expected", "f64", [BATCH, SIZES[-1]], h.astype("<f8").tobytes()))
    body = b"HIDITNSR" + struct.pack("<II", 1, len(entries)) + b"".join(entries)
    data = body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "mlp_golden.bin")
    with open(path, "wb") as f:
        f.write(data)
    print(f"wrote {path} ({len(data)} bytes)")


if __name__ == "__main__":
    main()
