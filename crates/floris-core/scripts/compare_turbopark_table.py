"""Compares floris-core's TurbOPark overlap table with FLORIS 4.7's turbopark_lookup_table.mat.

floris-core computes the table itself (wake/velocity/turbopark.rs, `overlap`); FLORIS ships it
as a MATLAB file. This script reads FLORIS's file from the installed package (scipy.io.loadmat;
it is not copied anywhere) and the raw table the example writes, checks the grids agree and
prints the largest absolute and relative differences.

Usage (floris==4.7 in a venv outside the repo):
  cargo run -p floris-core --release --example turbopark_table -- target/turbopark_table.f64
  <venv>/bin/python compare_turbopark_table.py target/turbopark_table.f64
"""
import os, sys

import numpy as np
import scipy.io
import floris

mat = os.path.join(os.path.dirname(floris.__file__), "core", "wake_velocity",
                   "turbopark_lookup_table.mat")
t = scipy.io.loadmat(mat)["overlap_lookup_table"][0][0]
dist, radius, theirs = t[0][0], t[1][0], t[2]
ours = np.fromfile(sys.argv[1], dtype="<f8").reshape(len(dist), len(radius))
assert np.max(np.abs(dist - np.arange(len(dist)) / 100)) < 1e-14
assert np.max(np.abs(radius - np.arange(len(radius)) / 100)) < 1e-14
diff = np.abs(ours - theirs)
i, j = np.unravel_index(np.argmax(diff), diff.shape)
rel = diff / np.maximum(np.abs(theirs), 1e-300)
k, l = np.unravel_index(np.argmax(rel), rel.shape)
print(f"grid {theirs.shape}: max |ours - FLORIS| = {diff.max():.3e} at d = {dist[i]:.2f}, "
      f"R/sigma = {radius[j]:.2f} (value {theirs[i, j]:.6e})")
print(f"max relative difference {rel.max():.3e} at d = {dist[k]:.2f}, R/sigma = {radius[l]:.2f} "
      f"(value {theirs[k, l]:.3e}); over values > 1e-6: "
      f"{rel[np.abs(theirs) > 1e-6].max():.3e}")

# An independent reference on sampled nodes: F(d, R) = 2·P(X ≤ R²)/R² with X non-central
# chi-square (2 degrees of freedom, non-centrality d²), i.e. 2(1 − Q₁(d, R))/R² (Marcum Q).
from scipy.stats import ncx2

rng = np.random.default_rng(0)
nodes = list(zip(rng.integers(0, len(dist), 200), rng.integers(1, len(radius), 200)))
nodes.append((i, j))
ref = np.array([2 * ncx2.cdf(radius[b] ** 2, 2, dist[a] ** 2) / radius[b] ** 2 for a, b in nodes])
e_ours = max(abs(ours[a, b] - r) for (a, b), r in zip(nodes, ref))
e_floris = max(abs(theirs[a, b] - r) for (a, b), r in zip(nodes, ref))
print(f"against 2(1 - Q1(d, R))/R^2 on {len(nodes)} nodes: max |ours - it| = {e_ours:.3e}, "
      f"max |FLORIS - it| = {e_floris:.3e}")
