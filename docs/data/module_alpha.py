"""α = exp(log α) of every module learner at the end of its phase, from a study's HASAC checkpoints
(docs/design/hasac.md quotes it for results/sequence-quick; checkpoints are not committed, rerun the study to get them).

    .venv/bin/python docs/data/module_alpha.py results/sequence-quick
"""
import glob
import json
import math
import struct
import sys

alphas = []
for path in sorted(glob.glob(f"{sys.argv[1]}/sequence/*/seed*/hasac/*/*.safetensors")):
    if not path.endswith(("/reach.safetensors", "/pull-lever.safetensors")):
        continue
    raw = open(path, "rb").read()
    n = struct.unpack("<Q", raw[:8])[0]
    start, _ = json.loads(raw[8:8 + n])["entropy"]["data_offsets"]  # f64: log α, Adam m, v, t
    alphas.append(math.exp(struct.unpack("<d", raw[8 + n + start:16 + n + start])[0]))
alphas.sort()
print(f"{len(alphas)} module learners: α min {alphas[0]:.4f}, median {alphas[len(alphas) // 2]:.4f}, max {alphas[-1]:.4f}")
