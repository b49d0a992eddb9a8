"""Figure of a region-of-attraction study: converged fraction and time to converge against the initial angle."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from aeromanip.io import atomic_path


def roa_figure(study):
    """A matplotlib figure of a :class:`aeromanip.study.RoaStudy`: left, the fraction of runs that
    converged in each initial-angle bin (with its binomial standard error), one curve per law;
    middle and right, the median time to converge (s) and peak base torque (N m, log scale) of the
    converged runs in each bin."""
    edges = np.degrees(study.samples.edges)
    mid = (edges[:-1] + edges[1:]) / 2
    b, nb = study.bin_of(), len(mid)
    counts = np.maximum(np.bincount(b, minlength=nb), 1)
    fig, (left, middle, right) = plt.subplots(1, 3, figsize=(15, 4.2), constrained_layout=True)
    styles = [("o", "-"), ("s", "--"), ("^", "-."), ("v", ":")]  # curves that coincide stay visible
    for k, (label, frac, r) in enumerate(zip(study.labels, study.success(), study.results)):
        marker, ls = styles[k % len(styles)]
        se = np.sqrt(frac * (1 - frac) / counts)
        left.errorbar(mid, frac, yerr=se, marker=marker, ls=ls, ms=4, capsize=2, label=label)
        for a, value in ((middle, r.settle_time_s), (right, r.peak_torque_nm)):
            median = [np.median(value[(b == i) & r.settled]) if np.any((b == i) & r.settled) else np.nan for i in range(nb)]
            a.plot(mid, median, marker=marker, ls=ls, ms=4, label=label)
    omega = np.linalg.norm(study.samples.omega, axis=1).max()
    runs = len(study.samples.angle)
    left.set(xlabel="initial attitude error [deg]", ylabel="converged fraction", xlim=(0, 180), ylim=(-0.02, 1.02),
             title=f"{runs} runs per law" + (f", |ω0| ≤ {omega:.2g} rad/s" if omega > 0 else ", at rest"))
    middle.set(xlabel="initial attitude error [deg]", ylabel="median time to converge [s]", xlim=(0, 180),
              title=f"converged: within {study.settle[0]:g} rad and {study.settle[1]:g} m by {study.duration_s:g} s")
    right.set(xlabel="initial attitude error [deg]", ylabel="median peak base torque [N m]", xlim=(0, 180), yscale="log",
               title="converged runs")
    for a in (left, middle, right):
        a.set_xticks(np.arange(0, 181, 30))
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    return fig


def write_roa_figure(study, path) -> None:
    """Write :func:`roa_figure` of ``study`` as a PNG to ``path``."""
    fig = roa_figure(study)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120)
    plt.close(fig)
