#!/usr/bin/env python3
"""A pipeflow run file (HDF5, H5MD layout) in numpy arrays, and a short summary of it.

    read_run.py RUN.h5

The layout is that of README "The HDF5 run file": the flow samples are H5MD time series
observables/NAME/{step, time, value}, the grains' snapshots particles/grains/NAME/{step, time, value}.
Units are SI; axial quantities are downward positive. Other scripts import read_run() from here.
"""
import argparse
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np


@dataclass
class Run:
    code_identity: str              # of the pipeflow-worker that wrote the file
    author: str                     # who ran it (h5md/author/name)
    time: np.ndarray                # s, of each sample, [T]
    mean_axial_velocity: np.ndarray  # m/s, <-v_z> of each sample, [T]
    mass_flux: np.ndarray           # kg/s, Q = N m <-v_z> / L, [T]
    packing_fraction: np.ndarray    # phi(t, z), [T, slabs], slabs from z = 0 up
    slab_centres: np.ndarray        # m, z of each slab's centre, [slabs]
    settle_time: float              # s: the summary's statistics start here
    length: float                   # m, L: the pipe is periodic in z over [0, L)
    wall_diameter: float            # m, D' (the nominal D widened for a texture's beads)
    particle_diameter: float        # m
    snapshot_time: float            # s, of the last snapshot
    positions: np.ndarray           # m, [N, 3] at snapshot_time, z wrapped into [0, L)

    def steady(self) -> np.ndarray:
        """Which samples the summary's statistics cover: those from the settle time on."""
        return self.time >= self.settle_time


def read_run(path: Path) -> Run:
    with h5py.File(path, "r") as f:
        observables = f["observables"]
        grains = f["particles/grains"]
        return Run(
            code_identity=f.attrs["pipeflow_code_identity"].decode(),
            author=f["h5md/author"].attrs["name"].decode(),
            time=observables["mean_axial_velocity/time"][:],
            mean_axial_velocity=observables["mean_axial_velocity/value"][:],
            mass_flux=observables["mass_flux/value"][:],
            packing_fraction=observables["packing_fraction/value"][:],
            slab_centres=observables["slab_centres"][:],
            settle_time=float(f["parameters/derived/settle_time"][()]),
            length=float(grains["box/edges"][2]),
            wall_diameter=float(grains["box/edges"][0]),
            particle_diameter=float(grains["diameter"][()]),
            snapshot_time=float(grains["position/time"][-1]),
            positions=grains["position/value"][-1],  # reads the last snapshot only
        )


def print_summary(path: Path, run: Run) -> None:
    steady = run.steady()
    radius = np.hypot(run.positions[:, 0], run.positions[:, 1])
    z = run.positions[:, 2]
    rows = [
        ("file", f"{path} (code {run.code_identity})"),
        ("author", run.author),
        ("pipe", f"D' = {run.wall_diameter:.6g} m, L = {run.length:.6g} m, "
                 f"{len(run.slab_centres)} slabs"),
        ("slab centres", f"z = {run.slab_centres[0]:.6g} to {run.slab_centres[-1]:.6g} m"),
        ("samples", f"{len(run.time)}, t = {run.time[0]:.6g} to {run.time[-1]:.6g} s"),
        ("statistics", f"{steady.sum()} samples from t = {run.settle_time:.6g} s"),
    ]
    if steady.any():  # else the run ended before the settle time, as its summary says
        rows += [
            ("mean axial velocity", f"{run.mean_axial_velocity[steady].mean():.6g} m/s"),
            ("mass flux", f"{run.mass_flux[steady].mean():.6g} kg/s"),
        ]
    rows += [
        ("mean packing fraction", f"{run.packing_fraction.mean():.6g}"),
        ("grains", f"{len(run.positions)} at t = {run.snapshot_time:.6g} s"),
        ("grain centres", f"r <= {radius.max():.6g} m, z in [{z.min():.6g}, {z.max():.6g}] m"),
    ]
    for name, value in rows:
        print(f"{name:<22}{value}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="run file written by pipeflow-worker (RUN.h5)")
    args = parser.parse_args()
    print_summary(args.run, read_run(args.run))


if __name__ == "__main__":
    main()
