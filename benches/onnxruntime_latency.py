"""Batch-1 latency of an ONNX policy in onnxruntime, to set beside `signbot bench`'s tract figure.

    python3 benches/onnxruntime_latency.py [policies/yes/policy.onnx] [--runs 2000] [--json]

One thread (as the node's control loop uses one core), the same input as the tract benchmark.
"""
import argparse
import json
import time

import numpy as np
import onnxruntime as ort


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model", nargs="?", default="policies/yes/policy.onnx")
    ap.add_argument("--runs", type=int, default=2000)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    opts.inter_op_num_threads = 1
    sess = ort.InferenceSession(a.model, opts, providers=["CPUExecutionProvider"])
    inp = sess.get_inputs()[0]
    n = int(inp.shape[1])
    x = np.array([[((i * 7919) % 100) * 0.01 for i in range(n)]], dtype=np.float32)
    feed = {inp.name: x}
    for _ in range(a.runs // 10 + 1):
        sess.run(None, feed)
    times = []
    for _ in range(a.runs):
        t0 = time.perf_counter()
        sess.run(None, feed)
        times.append((time.perf_counter() - t0) * 1e6)
    times.sort()
    r = {
        "model": a.model,
        "onnxruntime": ort.__version__,
        "median_us": times[len(times) // 2],
        "p99_us": times[min(len(times) - 1, len(times) * 99 // 100)],
        "runs": len(times),
    }
    if a.json:
        print(json.dumps(r))
    else:
        print(f"onnxruntime {r['onnxruntime']} (batch 1, 1 thread): median {r['median_us']:.1f} µs, "
              f"p99 {r['p99_us']:.1f} µs over {r['runs']} runs of {a.model}")


if __name__ == "__main__":
    main()
