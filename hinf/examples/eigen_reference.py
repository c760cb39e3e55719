"""High-precision reference spectra for `cargo run --example eigen_compare`.

Reads DIR/matrices.json (written by `eigen_compare --dump DIR`: {name: {"a": rows}}),
computes the eigenvalues (and, for the matrices named in SVD_FOR, the singular values)
with mpmath at 30 significant digits (QR algorithm in multiprecision arithmetic, mpmath.eig
/ mpmath.svd_r), and writes DIR/reference.json ({name: {"eig": [[re, im], ...], "sv": [...]}},
numbers as decimal strings). The input floats are converted exactly. Results are written
after every matrix, smallest first.

Usage: python eigen_reference.py DIR   (needs mpmath; gmpy2 makes it about 1.5x faster)
"""
import json
import sys
import time

import mpmath

mpmath.mp.dps = 30
SVD_FOR = ("passenger_cont_P_53", "passenger_disc_CL_122")

d = sys.argv[1]
mats = json.load(open(f"{d}/matrices.json"))
out = {}
for name in sorted(mats, key=lambda k: len(mats[k]["a"])):
    a = mpmath.matrix([[mpmath.mpf(x) for x in row] for row in mats[name]["a"]])
    t = time.time()
    ev = mpmath.eig(a, left=False, right=False)
    rec = {"eig": [[mpmath.nstr(z.real, 25), mpmath.nstr(z.imag, 25)] for z in map(mpmath.mpc, ev)]}
    if name in SVD_FOR:
        sv = mpmath.svd_r(a, compute_uv=False)
        rec["sv"] = sorted((mpmath.nstr(s, 25) for s in sv), key=lambda s: -float(s))
    out[name] = rec
    json.dump(out, open(f"{d}/reference.json", "w"))
    print(f"{name}: n={len(mats[name]['a'])} {time.time() - t:.0f} s", flush=True)
