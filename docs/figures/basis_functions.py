"""The four Hermite basis functions and their first derivatives, from hermite.hermite_basis."""

import matplotlib.pyplot as plt
import numpy as np

import hermite

t = np.linspace(0.0, 1.0, 201)
values = hermite.hermite_basis(t)  # shape (201, 4): h1, h2, h3, h4
slopes = hermite.hermite_basis(t, nu=1)  # their derivatives
labels = [
    "$h_1$ (weight of $P_0$)",
    "$h_2$ (weight of $T_0$)",
    "$h_3$ (weight of $P_1$)",
    "$h_4$ (weight of $T_1$)",
]

figure, (left, right) = plt.subplots(1, 2, figsize=(8.0, 3.4), sharex=True)
for j, label in enumerate(labels):
    left.plot(t, values[:, j], lw=2, label=label)
    right.plot(t, slopes[:, j], lw=2)
left.set_title("basis functions $h_j(t)$")
right.set_title("derivatives $h_j'(t)$")
for axes in (left, right):
    axes.axhline(0.0, color="0.5", lw=0.8)
    axes.set_xlabel("local parameter $t$")
left.legend(fontsize=8, loc="center left")
