#!/usr/bin/env python3
"""examples/python/read_run.py and plot_phi.py as a user runs them, on a file of pipeflow-worker run:
the summary read with h5py agrees with the worker's own, the packing fraction with the scene's fill, the
grains lie in the pipe; the image is a PNG of the figure's size that shows more than a flat colour.

    run_file_examples_test.py PIPEFLOW_WORKER

Exit 77 (skipped) where h5py, numpy or matplotlib is not installed (deploy/install-deps.sh installs them).
"""
import json
import re
import sys
import tempfile
from pathlib import Path

from example_test_support import ROOT, check, require_modules, run

EXAMPLES = ROOT / "examples" / "python"
DIAMETER, LENGTH, FILL_FRACTION = 3.5 * 1.2e-3, 0.1, 0.15  # the scene's D (smooth after the startup), L, Vf
DURATION, GRAVITY = 0.06, 9.81
# df3.5-smooth-short for 0.06 s: 230 spheres in a 0.1 m pipe, 83 slabs, 61 samples, about a second.
SCENE = ROOT / "examples" / "df3.5-smooth-short.scene"
OVERRIDES = (f"run.duration={DURATION}", "run.startup.duration=0.02", "measure.settle_time=0.04",
             "measure.snapshot_interval=0.03")


def summary_rows(text: str) -> dict[str, str]:
    """read_run.py's output: a name, then its value from column 22 on."""
    return {line[:22].strip(): line[22:] for line in text.splitlines()}


def numbers(pattern: str, text: str) -> list[float]:
    """The numbers that pattern's groups match in text (the whole of it)."""
    match = re.fullmatch(pattern, text)
    check(match is not None, f"'{text}' is not of the form {pattern}")
    return [float(group) for group in match.groups()]


def test_read_run(run_file: Path, summary: dict) -> None:
    rows = summary_rows(run(sys.executable, EXAMPLES / "read_run.py", run_file).stdout)
    check(rows["pipe"] == f"D' = {DIAMETER:g} m, L = {LENGTH:g} m, 83 slabs", rows["pipe"])
    check(rows["author"] != "" and rows["author"] != "unknown", rows["author"])
    # 83 slabs of L / 83: the first centre half a slab above z = 0, the last half a slab below L.
    low, high = numbers(r"z = (\S+) to (\S+) m", rows["slab centres"])
    check(abs(low - LENGTH / 166) < 1e-8 and abs(high - LENGTH * 165 / 166) < 1e-8, rows["slab centres"])
    check(rows["samples"].startswith("61, t = 0 to "), rows["samples"])  # one at the start, one per ms
    check(rows["statistics"].startswith(f"{summary['samples']} samples from t = 0.04 s"), rows["statistics"])
    for name, unit in (("mean axial velocity", "m/s"), ("mass flux", "kg/s")):
        value, printed_unit = rows[name].split()
        worker = summary[name.replace(" ", "_")]
        check(printed_unit == unit and abs(float(value) / worker - 1) < 1e-5,
              f"{name}: read_run.py {rows[name]}, the worker {worker}")
    # Falling from rest, the packing is slower than free fall.
    velocity = summary["mean_axial_velocity"]
    check(0 < velocity < GRAVITY * DURATION, f"<v_z> = {velocity} m/s")
    # The slabs' phi averages to N V_p / (pi D^2 L / 4), the fill fraction up to N's rounding (0.15021).
    check(abs(float(rows["mean packing fraction"]) - FILL_FRACTION) < 1e-3, rows["mean packing fraction"])
    count, snapshot_time = numbers(r"(\d+) at t = (\S+) s", rows["grains"])
    check(count == int(summary["particles"]) and abs(snapshot_time - DURATION) < 1e-6, rows["grains"])
    centres = rows["grain centres"]
    radius, z_low, z_high = numbers(r"r <= (\S+) m, z in \[(\S+), (\S+)\] m", centres)
    check(0.25 * DIAMETER < radius < 0.5 * DIAMETER and 0 <= z_low < z_high < LENGTH, centres)


def test_plot_phi(run_file: Path, image_file: Path) -> None:
    printed = run(sys.executable, EXAMPLES / "plot_phi.py", run_file, "-o", image_file).stdout
    low, high = numbers(r".*, colours from φ = (\S+) to (\S+)\n", printed)
    check(0 <= low < high < 1, printed)
    check(image_file.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", f"{image_file} is not a PNG")
    import matplotlib.image  # here, after main's check that they are installed
    import numpy as np
    pixels = matplotlib.image.imread(image_file)
    check(pixels.shape[:2] == (540, 960), f"{image_file} is {pixels.shape}, not 960 x 540 (8 x 4.5 in, 120 dpi)")
    # Inside the axes (most of the figure): phi in several colours, not one fill. A slab's phi goes in
    # steps of 0.054 (one grain), about five of them between the colour limits.
    inside = pixels[100:440, 150:700]
    colours = np.unique(inside.reshape(-1, inside.shape[2]), axis=0)
    check(len(colours) >= 4, f"the plot of {image_file} has only {len(colours)} colours")


def main() -> None:
    require_modules("h5py", "numpy", "matplotlib")
    worker = sys.argv[1]
    with tempfile.TemporaryDirectory(prefix="pipeflow-python-test-") as directory:
        run_file = Path(directory) / "run.h5"
        sets = [argument for value in OVERRIDES for argument in ("--set", value)]
        summary = json.loads(run(worker, "run", SCENE, *sets, "--out", run_file, "--json").stdout)
        test_read_run(run_file, summary)
        test_plot_phi(run_file, Path(directory) / "phi.png")
    print("PASS: read_run.py and plot_phi.py on a run of df3.5-smooth-short")


if __name__ == "__main__":
    main()
