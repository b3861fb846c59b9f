#!/usr/bin/python3
"""Training throughput, carmen against PyTorch, measured side by side in one run.

Same network (216-216-27, sigmoid hidden, linear output), same number of samples, batch size,
optimiser (Adam, lr 1e-3) and epochs, random data. Prints seconds per epoch of each and the
ratio. Usage: scripts/bench_train.py [build dir] [samples] [epochs] [batch] [torch threads]
"""
import json
import subprocess
import sys
import time


def carmen_epoch(build, samples, epochs, batch, threads):
    out = subprocess.run([f"{build}/host/bench_train", str(samples), str(epochs), str(batch),
                          str(threads)], check=True, capture_output=True, text=True).stdout
    return json.loads(out)["seconds_per_epoch"]


def torch_epoch(samples, epochs, batch, threads):
    import torch
    torch.set_num_threads(threads)
    torch.manual_seed(1)
    x = torch.randn(samples, 216)
    y = torch.randn(samples, 27)
    model = torch.nn.Sequential(torch.nn.Linear(216, 216), torch.nn.Sigmoid(),
                                torch.nn.Linear(216, 27))
    opt = torch.optim.Adam(model.parameters(), lr=1e-3)
    loss_fn = torch.nn.MSELoss()
    times = []
    for _ in range(epochs):
        t0 = time.perf_counter()
        perm = torch.randperm(samples)
        for i in range(0, samples, batch):
            idx = perm[i:i + batch]
            opt.zero_grad()
            loss = loss_fn(model(x[idx]), y[idx])
            loss.backward()
            opt.step()
        times.append(time.perf_counter() - t0)
    return sum(times) / len(times)


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else "build"
    samples = int(sys.argv[2]) if len(sys.argv) > 2 else 155000
    epochs = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    batch = int(sys.argv[4]) if len(sys.argv) > 4 else 128
    threads = int(sys.argv[5]) if len(sys.argv) > 5 else 2
    c1 = carmen_epoch(build, samples, epochs, batch, 1)
    t = torch_epoch(samples, epochs, batch, threads)
    print(f"samples {samples}, batch {batch}, Adam, {epochs} epochs")
    print(f"carmen  (1 thread):   {c1:.3f} s/epoch")
    print(f"PyTorch ({threads} threads): {t:.3f} s/epoch ({__import__('torch').__version__})")
    print(f"ratio PyTorch / carmen: {t / c1:.1f}x")


if __name__ == "__main__":
    main()
