#!/usr/bin/env python3
"""Google Benchmark JSON -> a markdown table (median of repetitions; counters included)."""
import json
import sys


def fmt_time(ns):
    if ns >= 1e6:
        return f"{ns / 1e6:.3f} ms"
    if ns >= 1e3:
        return f"{ns / 1e3:.2f} µs"
    return f"{ns:.1f} ns"


def main(path):
    data = json.load(open(path))
    rows = [b for b in data["benchmarks"] if b.get("aggregate_name") in (None, "median")]
    name = path.rsplit("/", 1)[-1].removesuffix(".json")
    print(f"### {name}\n")
    print("| benchmark | time | CPU | items/s | counters |")
    print("|---|---|---|---|---|")
    skip = {"name", "run_name", "run_type", "repetitions", "repetition_index", "threads",
            "iterations", "real_time", "cpu_time", "time_unit", "aggregate_name",
            "aggregate_unit", "family_index", "per_family_instance_index", "items_per_second",
            "bytes_per_second", "label", "error_occurred", "error_message"}
    scale = {"ns": 1, "us": 1e3, "ms": 1e6, "s": 1e9}
    for b in rows:
        unit = scale[b.get("time_unit", "ns")]
        counters = ", ".join(f"{k}={v:.4g}" for k, v in b.items() if k not in skip
                             and isinstance(v, (int, float)))
        ips = b.get("items_per_second")
        ips_s = f"{ips / 1e6:.1f} M" if ips else ""
        print(f"| `{b['run_name']}` | {fmt_time(b['real_time'] * unit)} | "
              f"{fmt_time(b['cpu_time'] * unit)} | {ips_s} | {counters} |")
    print()


if __name__ == "__main__":
    for p in sys.argv[1:]:
        main(p)
