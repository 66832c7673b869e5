"""The XDMF beside a run file, as ParaView reads it (run by xdmf_test.sh).

A short run with a texture and five snapshots; the run file and its XDMF are then moved together to
another directory and read from a third, by VTK's XDMF 2 reader (ParaView's "XDMF Reader") and, where
paraview.simple imports, by ParaView itself with the reader it picks for the file. The reader must see
every snapshot as a time step holding that snapshot's values in the run file, bit for bit (against
h5dump), with the grains' velocity, angular velocity and radius as point data, the beads and the wall.
VTK's Xdmf3 reader is not tried: it skips hyperslabs (runfile/xdmf_writer.h), and ParaView must not
pick it for the file.

    xdmf_test.py PIPEFLOW_WORKER

Exit 77 (skipped) without h5dump (deploy/install-deps.sh installs hdf5-tools).
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

from vtkmodules.vtkCommonDataModel import vtkCompositeDataSet
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline
from vtkmodules.vtkIOXdmf2 import vtkXdmfReader

SCENE = """# a tiny flow, with a helix of beads and five snapshots
seed: 3
particles { fill_fraction: 0.15 }
pipe { diameter_ratio: 4 length: 0.01 }
texture { helix { wavelength: 0.005 } }
run { duration: 0.002 }
measure { sample_interval: 0.0002 snapshot_interval: 0.0005 }
"""
LENGTH = 0.01
SNAPSHOTS = 5  # t = 0, 0.5, 1, 1.5 and 2 ms
WALL_SIDES = 64


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def derived(summary, name):
    for value in summary["derived"]:
        if value["group"] == "" and value["name"] == name:
            return float(value["number"] if "number" in value else value["count"])
    fail("the summary has no derived value " + name)


def h5dump_values(h5dump, run_file, dataset, start, count):
    """The values of a hyperslab of a dataset of the run file, as h5dump prints them (17 digits)."""
    printed = subprocess.run(
        [h5dump, "-d", dataset, "-s", ",".join(map(str, start)), "-c", ",".join(map(str, count)), "-y",
         "-m", "%.17g", run_file], capture_output=True, text=True, check=True).stdout
    data = printed[printed.index("DATA {") + len("DATA {"):]
    return [float(v) for v in data[:data.index("}")].replace(",", " ").split()]


def tuples(array):
    return [value for i in range(array.GetNumberOfTuples()) for value in array.GetTuple(i)]


def leaves(data):
    """The data sets of a multiblock output by name."""
    found = {}
    iterator = data.NewIterator()
    iterator.InitTraversal()
    while not iterator.IsDoneWithTraversal():
        found[iterator.GetCurrentMetaData().Get(vtkCompositeDataSet.NAME())] = iterator.GetCurrentDataObject()
        iterator.GoToNextItem()
    return found


def point_array(data, name, components, what):
    array = data.GetPointData().GetArray(name)
    check(array is not None, f"{what}: no point data {name}")
    check(array.GetNumberOfComponents() == components,
          f"{what}: {name} has {array.GetNumberOfComponents()} components, not {components}")
    check(array.GetNumberOfTuples() == data.GetNumberOfPoints(), f"{what}: {name} is not one value per point")
    return tuples(array)


def check_reader(reader, name, xdmf, run_file, summary, h5dump):
    """Every time step against the run file, and the beads and the wall."""
    reader.SetFileName(xdmf)
    reader.UpdateInformation()
    times = list(reader.GetOutputInformation(0).Get(vtkStreamingDemandDrivenPipeline.TIME_STEPS()) or [])
    check(len(times) == SNAPSHOTS, f"{name}: {len(times)} time steps, not the {SNAPSHOTS} snapshots")
    check(times[0] == 0 and all(a < b for a, b in zip(times, times[1:])), f"{name}: times {times}")
    check(abs(times[-1] - summary["simulated_time"]) < 1e-12, f"{name}: the last time is {times[-1]}")
    grains = int(summary["particles"])  # a string: protobuf's JSON writes 64-bit integers so
    for row, time in enumerate(times):
        what = f"{name} at t = {time}"
        reader.UpdateTimeStep(time)
        blocks = leaves(reader.GetOutputDataObject(0))
        check({"grains", "beads", "wall"} <= set(blocks), f"{what}: blocks {sorted(blocks)}")

        data = blocks["grains"]
        check(data.GetNumberOfPoints() == grains, f"{what}: {data.GetNumberOfPoints()} grains, not {grains}")
        check(data.GetNumberOfCells() == grains, f"{what}: {data.GetNumberOfCells()} cells: not one per grain")
        positions = [data.GetPoint(i)[k] for i in range(grains) for k in range(3)]
        for dataset, values in (("position", positions),
                                ("velocity", point_array(data, "velocity", 3, what)),
                                ("angular_velocity", point_array(data, "angular_velocity", 3, what))):
            stored = h5dump_values(h5dump, run_file, f"/particles/grains/{dataset}/value", (row, 0, 0), (1, grains, 3))
            check(values == stored, f"{what}: {dataset} is not row {row} of the run file's")
        radius = derived(summary, "particle_radius")
        check(all(r == radius for r in point_array(data, "radius", 1, what)), f"{what}: grain radii != {radius}")

        data = blocks["beads"]
        beads = int(derived(summary, "bead_count"))
        check(data.GetNumberOfPoints() == beads, f"{what}: {data.GetNumberOfPoints()} beads, not {beads}")
        check([data.GetPoint(i)[k] for i in range(beads) for k in range(3)] ==
              h5dump_values(h5dump, run_file, "/particles/beads/position", (0, 0), (beads, 3)),
              f"{what}: the beads are not the run file's")
        radius = derived(summary, "bead_diameter") / 2
        check(all(r == radius for r in point_array(data, "radius", 1, what)), f"{what}: bead radii != {radius}")

        data = blocks["wall"]
        wall_radius = derived(summary, "wall_diameter") / 2
        check(data.GetNumberOfCells() == WALL_SIDES, f"{what}: the wall has {data.GetNumberOfCells()} faces")
        for i in range(data.GetNumberOfPoints()):
            x, y, z = data.GetPoint(i)
            check(abs(math.hypot(x, y) - wall_radius) < 1e-12 * wall_radius and z in (0, LENGTH),
                  f"{what}: wall point {(x, y, z)} is not on a cylinder of radius {wall_radius}, z = 0 or L")
        check(data.GetBounds()[4:] == (0, LENGTH), f"{what}: the wall spans z {data.GetBounds()[4:]}")
    print(f"{name}: {len(times)} time steps of {grains} grains, {beads} beads, the wall: as in the run file")


def check_paraview(xdmf, summary):
    """ParaView itself: the reader it picks for the file, and the grains at the last time step."""
    from paraview import servermanager, simple
    source = simple.OpenDataFile(xdmf)
    check(source is not None, "ParaView opens no reader for " + xdmf)
    check(source.GetXMLName() == "XdmfReader", f"ParaView opens {xdmf} with {source.GetXMLName()}")
    times = list(source.TimestepValues)
    check(len(times) == SNAPSHOTS, f"ParaView: {len(times)} time steps")
    source.UpdatePipeline(times[-1])
    blocks = leaves(servermanager.Fetch(source))
    grains = blocks.get("grains")
    count = int(summary["particles"])  # a string: protobuf's JSON writes 64-bit integers so
    check(grains is not None and grains.GetNumberOfPoints() == count,
          f"ParaView: no grains block of {count} points in {sorted(blocks)}")
    print(f"ParaView, {source.GetXMLLabel()}: {len(times)} time steps, blocks {sorted(blocks)}")


def main():
    worker = os.path.abspath(sys.argv[1])
    h5dump = shutil.which("h5dump")
    if h5dump is None:
        print("SKIP: h5dump is not installed (deploy/install-deps.sh installs hdf5-tools)")
        sys.exit(77)
    with tempfile.TemporaryDirectory(prefix="pipeflow-xdmf-test.") as tmp:
        written, moved = os.path.join(tmp, "written"), os.path.join(tmp, "moved")
        os.mkdir(written)
        with open(os.path.join(tmp, "tiny.scene"), "w") as scene:
            scene.write(SCENE)
        run = subprocess.run([worker, "run", "tiny.scene", "--out", "written/run.h5", "--json"], cwd=tmp,
                             capture_output=True, text=True)
        check(run.returncode == 0, "the run failed: " + run.stderr)
        summary = json.loads(run.stdout)
        check(sorted(os.listdir(written)) == ["run.h5", "run.xdmf2"], f"the run wrote {os.listdir(written)}")
        # The pair moves together; a reader finds the run file beside the XDMF, wherever it runs.
        shutil.move(written, moved)
        os.chdir(tmp)
        xdmf, run_file = os.path.join(moved, "run.xdmf2"), os.path.join(moved, "run.h5")

        check_reader(vtkXdmfReader(), "vtkXdmfReader", xdmf, run_file, summary, h5dump)
        try:
            import paraview.simple  # noqa: F401
        except ImportError:
            print("no paraview.simple in this Python: ParaView's own choice of reader not tried")
        else:
            check_paraview(xdmf, summary)


if __name__ == "__main__":
    main()
