#!/usr/bin/env python3
"""Writes tests/data/td3_golden.bin: three TD3 iterations computed by PyTorch, which
tests/test_rl_td3.cpp reproduces. Run once, from the repository root, with Debian's Python
(torch is needed only here, never to build or run the project):

    /usr/bin/python3 tests/data/make_td3_golden.py

The TD3 is the one of spec algorithm.md section 1 with the semantics of the PyTorch peer
(shared/peers/e2e/hrl_torch.py): input 32, action 8, bound 30, hidden 300-300 ReLU, tanh x bound,
twin critics in one Adam (lr 1e-3, weight decay 1e-4), actor Adam lr 1e-4, gamma 0.99, target
noise 0.2 clipped 0.5, Huber (smooth L1, mean) on both critics, actor loss -mean Q1(x, pi(x))
after the critic step, polyak 0.005 on the actor and critic targets, batch 128.

Every number comes from a 64-bit LCG that the C++ test computes to the same bits:
    state <- state * 6364136223846793005 + 1442695040888963407  (mod 2^64)
    value  = float32(float32((state >> 40) - 2^23) * 2^-23) * float32(scale)
  initial weights (stream seed 1): actor, then Q1, then Q2, each layer W (row-major, out x in)
    then b, scale float32(1 / sqrt(in)) (the range of torch's default init);
  batch (stream seed 2): x (128 x 32) scale 1, a (128 x 8) scale 30, r (128) scale 3,
    x2 (128 x 32) scale 1; done = 1 for rows 0, 10, 20, ... else 0;
  target noise draws (stream seed 3): update 0, 1, 2, each (128 x 8), scale 3.
Each update uses the same batch. The file holds, per update u = 0, 1, 2 (after the update):
  u<u>/stats          f64 (4)  critic loss (sum of both), actor loss, mean Q1(x, a), mean y
  u<u>/<net>          f32      every STRIDE-th value, from 0, of the flattened parameters of
                               actor, actor_target, critic (Q1 then Q2), critic_target
  u<u>/<net>_grad     f32      the same subsample of the gradients of actor (of the actor step)
                               and critic (of the critic step)
  stride              i64 (1)  STRIDE
in the repository's tensor file format (core/tensor_file.h)."""
import math
import os
import struct
import zlib

import numpy as np
import torch
import torch.nn.functional as F

torch.set_num_threads(1)

IN, ACT, BOUND, HID, BATCH = 32, 8, 30.0, 300, 128
GAMMA, TAU, NOISE, CLIP = 0.99, 0.005, 0.2, 0.5
UPDATES, STRIDE = 3, 101
MASK = (1 << 64) - 1


class Lcg:
    def __init__(self, seed):
        self.state = seed

    def values(self, n, scale):
        out = np.empty(n, np.float32)
        s = self.state
        for i in range(n):
            s = (s * 6364136223846793005 + 1442695040888963407) & MASK
            out[i] = (s >> 40) - (1 << 23)
        self.state = s
        return (out * np.float32(2.0 ** -23)) * np.float32(scale)


def mlp(sizes, gen):
    layers = []
    for i, o in zip(sizes[:-1], sizes[1:]):
        lin = torch.nn.Linear(i, o)
        scale = np.float32(1.0 / math.sqrt(i))
        with torch.no_grad():
            lin.weight.copy_(torch.from_numpy(gen.values(o * i, scale).reshape(o, i)))
            lin.bias.copy_(torch.from_numpy(gen.values(o, scale)))
        layers.append(lin)
    return layers


def run(layers, x, out_tanh):
    for k, lin in enumerate(layers):
        x = lin(x)
        if k + 1 < len(layers):
            x = torch.relu(x)
    return torch.tanh(x) * BOUND if out_tanh else x


def params(layers):
    return [p for lin in layers for p in (lin.weight, lin.bias)]


def flat(tensors):
    return torch.cat([t.detach().reshape(-1) for t in tensors]).numpy()


def main():
    gen = Lcg(1)
    actor = mlp([IN, HID, HID, ACT], gen)
    q1 = mlp([IN + ACT, HID, HID, 1], gen)
    q2 = mlp([IN + ACT, HID, HID, 1], gen)
    clone = lambda layers: [torch.nn.Linear(l.in_features, l.out_features) for l in layers]  # noqa: E731
    actor_t, q1_t, q2_t = clone(actor), clone(q1), clone(q2)
    with torch.no_grad():
        for src, dst in ((actor, actor_t), (q1, q1_t), (q2, q2_t)):
            for ps, pd in zip(params(src), params(dst)):
                pd.copy_(ps)
    opt_actor = torch.optim.Adam(params(actor), lr=1e-4)
    opt_critic = torch.optim.Adam(params(q1) + params(q2), lr=1e-3, weight_decay=1e-4)

    data = Lcg(2)
    x = torch.from_numpy(data.values(BATCH * IN, 1.0).reshape(BATCH, IN))
    a = torch.from_numpy(data.values(BATCH * ACT, BOUND).reshape(BATCH, ACT))
    r = torch.from_numpy(data.values(BATCH, 3.0).reshape(BATCH, 1))
    x2 = torch.from_numpy(data.values(BATCH * IN, 1.0).reshape(BATCH, IN))
    d = torch.tensor([[1.0 if b % 10 == 0 else 0.0] for b in range(BATCH)], dtype=torch.float32)
    noise_gen = Lcg(3)

    entries = [("stride", np.array([STRIDE], np.int64))]
    for u in range(UPDATES):
        z = torch.from_numpy(noise_gen.values(BATCH * ACT, 3.0).reshape(BATCH, ACT))
        # critic step toward the smoothed target
        with torch.no_grad():
            a2 = run(actor_t, x2, True)
            a2 = (a2 + (z * NOISE).clamp(-CLIP, CLIP)).clamp(-BOUND, BOUND)
            x2a2 = torch.cat([x2, a2], 1)
            y = r + GAMMA * (1.0 - d) * torch.min(run(q1_t, x2a2, False), run(q2_t, x2a2, False))
        xa = torch.cat([x, a], 1)
        v1, v2 = run(q1, xa, False), run(q2, xa, False)
        critic_loss = F.smooth_l1_loss(v1, y) + F.smooth_l1_loss(v2, y)
        opt_critic.zero_grad()
        critic_loss.backward()
        # saved now: the actor's backward below adds into the critic's gradients too
        critic_grad = flat([p.grad for p in params(q1) + params(q2)])
        opt_critic.step()
        # actor step through Q1 of the updated critic
        actor_loss = -run(q1, torch.cat([x, run(actor, x, True)], 1), False).mean()
        opt_actor.zero_grad()
        actor_loss.backward()
        opt_actor.step()
        entries_u = [
            ("stats", np.array([critic_loss.item(), actor_loss.item(), v1.mean().item(),
                                y.mean().item()], np.float64)),
        ]
        with torch.no_grad():
            for net, tgt in ((actor, actor_t), (q1, q1_t), (q2, q2_t)):
                for p, pt in zip(params(net), params(tgt)):
                    pt.mul_(1.0 - TAU).add_(p, alpha=TAU)
        entries_u += [
            ("actor", flat(params(actor))[::STRIDE]),
            ("actor_target", flat(params(actor_t))[::STRIDE]),
            ("critic", flat(params(q1) + params(q2))[::STRIDE]),
            ("critic_target", flat(params(q1_t) + params(q2_t))[::STRIDE]),
            ("actor_grad", flat([p.grad for p in params(actor)])[::STRIDE]),
            ("critic_grad", critic_grad[::STRIDE]),
        ]
        entries += [(f"u{u}/{name}", value) for name, value in entries_u]
        print(f"update {u}: critic loss {critic_loss.item():.6f} actor loss {actor_loss.item():.6f}")

    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "td3_golden.bin")
    write_tensor_file(path, entries)
    print(f"wrote {path} ({os.path.getsize(path)} bytes)")


def write_tensor_file(path, entries):
    dtypes = {np.dtype(np.float32): 1, np.dtype(np.float64): 2, np.dtype(np.int64): 3}
    out = bytearray(b"HIDITNSR")
    out += struct.pack("<II", 1, len(entries))
    for name, value in entries:
        value = np.ascontiguousarray(value)
        payload = value.astype(value.dtype.newbyteorder("<")).tobytes()
        out += struct.pack("<I", len(name)) + name.encode()
        out += struct.pack("<II", dtypes[value.dtype], value.ndim)
        out += b"".join(struct.pack("<Q", n) for n in value.shape)
        out += struct.pack("<Q", len(payload)) + payload
    out += struct.pack("<I", zlib.crc32(bytes(out)) & 0xFFFFFFFF)
    with open(path, "wb") as f:
        f.write(bytes(out))


if __name__ == "__main__":
    main()
