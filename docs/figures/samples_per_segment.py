"""Choosing samples per segment: the error table of the benchmark curve, and the fewest samples.

Both panels come from hermite.accuracy, the module behind ``python -m hermite error``, on the
shipped sample file (the benchmark curve of benchmarks/RESULTS.md).
"""

import matplotlib.pyplot as plt
import numpy as np

from hermite import accuracy

curve = accuracy.load_curve(accuracy.SAMPLE_FILE, alpha=0.0)
rows = accuracy.error_table(curve, timing=False)
order = accuracy.decay_order(rows)
tolerances = 10.0 ** -np.arange(2, 8)  # 1e-2 .. 1e-7 of the length
fewest = [accuracy.fewest_samples(curve, t) for t in tolerances]

figure, (left, right) = plt.subplots(1, 2, figsize=(9.6, 4.0))
accuracy.draw_error_table(rows, left)
left.set_title(f"error table: chord errors fall like $k^{{{order:.2f}}}$")
right.loglog(tolerances, fewest, "o-", label="fewest_samples (measured)")
guess = fewest[0] * np.sqrt(tolerances[0] / tolerances)
right.loglog(tolerances, guess, ":", color="0.4", label="$k \\propto$ tolerance$^{-1/2}$")
for t, k in zip(tolerances, fewest, strict=True):
    right.annotate(str(k), (t, k), textcoords="offset points", xytext=(4, 4), fontsize=7)
right.invert_xaxis()
right.set_xlabel("tolerance (max distance error / length)")
right.set_ylabel("samples per segment $k$")
right.set_title("fewest samples per segment that meet it")
right.legend(fontsize=8)
