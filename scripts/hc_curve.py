#!/usr/bin/env python3
"""Capacity against noise of the high-capacity mark, both schemes, measured with the hwm command line.

For each scheme (coded, paper) and payload length, the payload is embedded alone, then read back after uniform
noise of growing amplitude (a factor sqrt(2) apart, three seeds each) and after bbox quantisation of fewer and
fewer bits: the table gives the largest noise every seed survives and the fewest bits that still read.
docs/high_capacity.md quotes its output.

usage: scripts/hc_curve.py MESH [--hwm build/app/hwm] [--sizes 8,64,256,1024] [--seeds 3] [--markdown]
       [--schemes coded,paper] [--options "--hc-robustness 11 --hc-step 0.006"] (added to the coded scheme's)
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile


def run(cmd):
    return subprocess.run(cmd, capture_output=True, text=True)


def intact(hwm, mesh, levels, extra):
    r = run([hwm, "extract", mesh, "--key", "hc curve", "--max-levels", str(levels), "--json"] + extra)
    if r.returncode != 0:
        return False
    return bool(json.loads(r.stdout).get("high_capacity", {}).get("intact"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mesh")
    ap.add_argument("--hwm", default=os.path.join(os.path.dirname(__file__), "..", "build", "app", "hwm"))
    ap.add_argument("--sizes", default="8,64,256,1024")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("--schemes", default="coded,paper")
    ap.add_argument("--options", default="", help="more embed and extract options for the coded scheme")
    a = ap.parse_args()
    noises = [0.000005 * math.sqrt(2) ** k for k in range(17)]  # 0.0005% .. 0.128%
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for scheme in a.schemes.split(","):
            extra = ["--hc-scheme", scheme] + (["--paper"] if scheme == "paper" else a.options.split())
            for size in [int(s) for s in a.sizes.split(",")]:
                text = "".join(chr(33 + (i * 7) % 90) for i in range(size))
                marked = os.path.join(tmp, "m.off")
                r = run([a.hwm, "embed", a.mesh, marked, "--key", "hc curve", "--hc-text", text, "--json"] + extra)
                if r.returncode != 0:
                    rows.append((scheme, size, None, None, None, r.stderr.strip().splitlines()[-1]))
                    continue
                e = json.loads(r.stdout)
                levels = e["levels"]
                survived = 0.0
                for n in noises:
                    ok = True
                    for seed in range(1, a.seeds + 1):
                        att = os.path.join(tmp, "a.off")
                        run([a.hwm, "attack", marked, att, "--noise", repr(n), "--seed", str(seed)])
                        if not intact(a.hwm, att, levels, extra):
                            ok = False
                            break
                    if not ok:
                        break
                    survived = n
                fewest = None
                for bits in range(20, 5, -1):
                    att = os.path.join(tmp, "q.off")
                    run([a.hwm, "attack", marked, att, "--quantize", str(bits), "--quantize-mode", "bbox"])
                    if not intact(a.hwm, att, levels, extra):
                        break
                    fewest = bits
                model = e["high_capacity"].get("survives", {}).get("noise_percent")
                rows.append((scheme, size, survived * 100, fewest, model, ""))
    name = os.path.basename(a.mesh)
    if a.markdown:
        print(f"| {name} | payload (bytes) | noise survived, 3 seeds (% of the mean centroid distance) | fewest bbox bits | model's noise (%) |")
        print("|---|---|---|---|---|")
    for scheme, size, noise, bits, model, why in rows:
        if noise is None:
            line = (scheme + (" " + a.options if a.options and scheme == "coded" else ""), size, "refused: " + why, "-", "-")
        else:
            line = (scheme + (" " + a.options if a.options and scheme == "coded" else ""), size, "%.4g" % noise if noise > 0 else "< 0.0005", bits if bits else "> 20",
                    "%.3g" % model if model is not None else "-")
        print(("| " + " | ".join(str(x) for x in line) + " |") if a.markdown else "  ".join(str(x) for x in line))
    return 0


if __name__ == "__main__":
    sys.exit(main())
