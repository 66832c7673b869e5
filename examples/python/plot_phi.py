#!/usr/bin/env python3
"""The packing fraction phi(t, z) of a pipeflow run as an image: time across, height up.

    plot_phi.py RUN.h5 [-o phi.png] [--percentiles 1 99]

Plugs show as bright bands falling through the pipe (downward is -z). The colour limits are
percentiles of phi over the samples from the settle time on, so that the steady state fills the
colour map rather than the startup's extremes; values beyond them take the end colours.
"""
import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt
import numpy as np

from read_run import read_run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="run file written by pipeflow-worker (RUN.h5)")
    parser.add_argument("-o", "--out", type=Path, default=Path("phi.png"),
                        help="image file; its extension picks the format (default phi.png)")
    parser.add_argument("--percentiles", type=float, nargs=2, default=(1.0, 99.0), metavar=("LOW", "HIGH"),
                        help="colour limits as percentiles of the steady samples' phi (default 1 99)")
    args = parser.parse_args()

    run = read_run(args.run)
    steady = run.steady()
    if not steady.any():  # the run ended before its settle time: take all of it
        steady[:] = True
    low, high = np.percentile(run.packing_fraction[steady], args.percentiles)
    # Each sample's column spans half an interval either side of its time.
    half = 0.5 * (run.time[-1] - run.time[0]) / max(len(run.time) - 1, 1)

    # Antialiased: a long run's thousands of samples share each column of pixels.
    figure, axes = plt.subplots(figsize=(8, 4.5), layout="constrained")
    image = axes.imshow(run.packing_fraction.T, origin="lower", aspect="auto", interpolation="antialiased",
                        cmap="viridis", vmin=low, vmax=high,
                        extent=(run.time[0] - half, run.time[-1] + half, 0, run.length))
    axes.set_xlabel("t [s]")
    axes.set_ylabel("z [m]")
    axes.set_title(f"packing fraction φ(t, z): {args.run.name}")
    figure.colorbar(image, ax=axes, label="φ", extend="both")
    figure.savefig(args.out, dpi=120)
    print(f"{args.out}: φ(t, z), {run.packing_fraction.shape[0]} samples x {run.packing_fraction.shape[1]} "
          f"slabs, colours from φ = {low:.4g} to {high:.4g}")


if __name__ == "__main__":
    main()
