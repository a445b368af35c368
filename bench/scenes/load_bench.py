#!/usr/bin/env python3
"""Model load benchmark: fogscreen against one read() of the file and the peer PLY readers.

  bench/scenes/load_bench.py [--rounds N] [--bin DIR] [--peers DIR] [--extra NAME=PROGRAM] FILE...

Every contestant is a small program that loads FILE once, times the load inside its own process
(start-up excluded) and prints "ms=... points=... triangles=... maxrss_kb=...": bench_load_one
(fogscreen), bench_load_one --read (the yardstick), and the adapters build_peers.sh builds
(miniply_load, tinyply_load, happly_load; peers are tried on .ply files only). Rounds are
interleaved (each round runs every contestant once per file, in a rotating order) and the table
shows medians, fogscreen's ratio to read() and to the fastest peer, and peak RSS. --extra adds
another program with the same output (e.g. an older build of bench_load_one) as a column.
"""
import argparse
import os
import re
import statistics
import subprocess
import sys


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    m = re.search(r"ms=([\d.]+) points=(\d+) triangles=(\d+) maxrss_kb=(\d+)", p.stdout)
    if p.returncode != 0 or not m:
        return None
    return float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="+")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--bin", default="build/release/bench/scenes", help="folder with bench_load_one")
    ap.add_argument("--peers", default="build/peers", help="folder with the peer adapters (build_peers.sh)")
    ap.add_argument("--extra", action="append", default=[], help="NAME=PROGRAM, another contestant")
    a = ap.parse_args()

    one = os.path.join(a.bin, "bench_load_one")
    if not os.access(one, os.X_OK):
        sys.exit(f"{one} not found: build the bench_load_one target")
    contestants = [("fogscreen", [one]), ("read()", [one, "--read"])]
    for e in a.extra:
        name, prog = e.split("=", 1)
        contestants.append((name, prog.split()))
    peers = []
    for peer in ("miniply", "tinyply", "happly"):
        prog = os.path.join(a.peers, peer + "_load")
        if os.access(prog, os.X_OK):
            peers.append(peer)
            contestants.append((peer, [prog]))
        else:
            print(f"note: {peer} skipped ({prog} absent; run bench/scenes/build_peers.sh PEER_DIR)", file=sys.stderr)

    def loadavg():
        with open("/proc/loadavg") as fh:
            return " ".join(fh.read().split()[:3])

    load_start = loadavg()
    results = {(f, n): [] for f in a.files for n, _ in contestants}
    for r in range(a.rounds):
        for f in a.files:
            order = contestants[r % len(contestants):] + contestants[:r % len(contestants)]
            for name, cmd in order:
                if name in peers and not f.lower().endswith(".ply"):
                    continue
                out = run(cmd + [f])
                if out:
                    results[(f, name)].append(out)

    names = [n for n, _ in contestants]
    print(f"rounds={a.rounds} (interleaved), medians in ms, load average {load_start} at the start, "
          f"{loadavg()} at the end, {os.cpu_count()} CPUs")
    print("| file | MB | " + " | ".join(names) + " | fog/read() | fog/best peer | fog peak RSS MB |")
    print("|---" * (len(names) + 5) + "|")
    for f in a.files:
        med = {}
        for n in names:
            rs = results[(f, n)]
            med[n] = statistics.median(x[0] for x in rs) if rs else None
        cells = [f"{med[n]:.0f}" if med[n] is not None else "-" for n in names]
        fog = med["fogscreen"]
        rd = med["read()"]
        best = min((med[p] for p in peers if med[p] is not None), default=None)
        rss = max((x[3] for x in results[(f, "fogscreen")]), default=0) / 1024
        ratio_rd = f"{fog / rd:.2f}" if fog and rd else "-"
        ratio_peer = f"{fog / best:.2f}" if fog and best else "-"
        size = os.path.getsize(f) / 1e6
        print(f"| {os.path.basename(f)} | {size:.0f} | " + " | ".join(cells) +
              f" | {ratio_rd} | {ratio_peer} | {rss:.0f} |")


if __name__ == "__main__":
    main()
