#!/usr/bin/env python3
"""Submits a sweep to pipeflow-server over its gRPC contract, waits for it and prints its study.

    submit_sweep.py --server HOST:PORT SCENE --axis PATH=V1,V2,... [--axis ...] [--seeds N]

The sweep is the base scene SCENE (a scene file, protobuf text format or JSON) with every combination
of the axes' values, each PATH a scene field as `pipeflow-worker run --set` takes it; --seeds N adds
the axis seed = 1..N. The study has one row per point of the other axes, mean +- standard error over
the seeds, as `pipeflow study` prints it. Exit 0 when every job succeeded, 1 otherwise.

The Python modules of the contract (proto/pipeflow/v1/) are generated on each start with Debian's
protoc and grpc_python_plugin (packages protobuf-compiler, protobuf-compiler-grpc), into a temporary
directory or the one --stubs names.
"""
import argparse
import importlib
import shutil
import subprocess
import sys
import tempfile
import time
import uuid
from pathlib import Path
from types import SimpleNamespace

import grpc
from google.protobuf import json_format, text_format

PROTO_ROOT = Path(__file__).resolve().parents[2] / "proto"
PROTOS = ("pipeflow/v1/scene.proto", "pipeflow/v1/service.proto")
# Calls that may not have reached the server: tried again (a submission's request id makes that safe).
UNANSWERED = (grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.DEADLINE_EXCEEDED)


def generate_stubs(directory: Path) -> None:
    plugin = shutil.which("grpc_python_plugin")
    if plugin is None or shutil.which("protoc") is None:
        sys.exit("submit_sweep.py: needs protoc and grpc_python_plugin "
                 "(apt-get install protobuf-compiler protobuf-compiler-grpc)")
    subprocess.run(["protoc", f"-I{PROTO_ROOT}", f"--python_out={directory}", f"--grpc_python_out={directory}",
                    f"--plugin=protoc-gen-grpc_python={plugin}", *PROTOS], check=True)


def load_contract(stubs: Path | None) -> SimpleNamespace:
    """The generated modules: v1 (service.proto's messages) and grpc (its stubs)."""
    if stubs is None:
        with tempfile.TemporaryDirectory(prefix="pipeflow-stubs-") as temporary:
            return load_contract(Path(temporary))  # imported modules outlive their files
    stubs.mkdir(parents=True, exist_ok=True)
    generate_stubs(stubs)
    sys.path.insert(0, str(stubs.resolve()))
    return SimpleNamespace(v1=importlib.import_module("pipeflow.v1.service_pb2"),
                           grpc=importlib.import_module("pipeflow.v1.service_pb2_grpc"))


def axis_option(text: str) -> tuple[str, list[str]]:
    path, equals, values = text.partition("=")
    if not (path and equals and values):
        raise argparse.ArgumentTypeError(f"'{text}' is not PATH=V1,V2,...")
    return path, values.split(",")


def build_sweep(contract: SimpleNamespace, scene_file: Path, axes: list[tuple[str, list[str]]],
                seeds: int | None):
    text = scene_file.read_text()
    sweep = contract.v1.Sweep()
    if text.lstrip().startswith("{"):
        json_format.Parse(text, sweep.base)
    else:
        text_format.Parse(text, sweep.base)
    for path, values in axes:
        try:
            sweep.axes.add(path=path, values=[float(v) for v in values])
        except ValueError:  # enum names, booleans, messages: as --set writes them
            sweep.axes.add(path=path, text_values=values)
    if seeds is not None:
        sweep.axes.add(path="seed", range=contract.v1.IntegerRange(first=1, count=seeds))
    return sweep


def submit(stub, request, metadata, timeout: float):
    """SubmitSweep, sent again after 1 s and after 2 more while unanswered, as the C++ client does."""
    for attempt in (1, 2, 3):
        try:
            return stub.SubmitSweep(request, timeout=timeout, metadata=metadata)
        except grpc.RpcError as error:
            if attempt == 3 or error.code() not in UNANSWERED:
                raise
            time.sleep(attempt)


def wait_for(stub, request, metadata):
    """Follows Watch until every job of the sweep has finished (the stream then ends OK), printing the
    counts of its jobs by state as they change; returns the last counts. A stream that breaks is reopened,
    up to five times in a row."""
    counts, breaks = None, 0
    while True:
        try:
            for event in stub.Watch(request, metadata=metadata):
                breaks = 0
                if event.HasField("counts") and event.counts != counts:
                    counts = event.counts
                    print(f"{request.id}: {counts.queued} queued, {counts.running} running, {counts.succeeded} "
                          f"succeeded, {counts.failed} failed, {counts.cancelled} cancelled", file=sys.stderr)
            return counts
        except grpc.RpcError as error:
            breaks += 1
            if error.code() not in UNANSWERED or breaks > 5:
                raise
            print(f"watch: {error.code().name}, reopening in {breaks} s", file=sys.stderr)
            time.sleep(breaks)


def study_table(study) -> list[list[str]]:
    def estimate(e) -> str:
        return f"{e.mean:.4g} ± {e.standard_error:.2g}"

    header = [*study.parameters, "runs", "succeeded", "Q [kg/s]", "<v_z> [m/s]", "σ(ṁ0) [kg/s]", "jammed",
              "wall time [s]"]
    table = [header]
    for row in study.rows:
        values = {v.path: v.value for v in row.point_values}
        cells = [values.get(p, "") for p in study.parameters] + [str(row.runs), str(row.succeeded)]
        if row.succeeded:  # else no statistics: blank rather than zeros
            cells += [estimate(row.mass_flux), estimate(row.mean_axial_velocity),
                      estimate(row.mass_flux_z0_sigma), f"{row.jammed_fraction:.3g}", f"{row.wall_time.mean:.3g}"]
        table.append(cells + [""] * (len(header) - len(cells)))
    return table


def print_table(table: list[list[str]]) -> None:
    widths = [max(len(row[k]) for row in table) for k in range(len(table[0]))]
    for row in table:
        print("  ".join(cell.ljust(width) for cell, width in zip(row, widths)).rstrip())


def parse_arguments() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", default="127.0.0.1:50051", help="HOST:PORT (default 127.0.0.1:50051)")
    parser.add_argument("--tls-ca", type=Path, help="PEM root certificates: connect with TLS")
    parser.add_argument("--token-file", type=Path,
                        help="the client token, sent on every call as 'authorization: Bearer TOKEN' "
                             "(a server off loopback asks for it)")
    parser.add_argument("--timeout", type=float, default=30, help="deadline of each unary call, s (default 30)")
    parser.add_argument("--stubs", type=Path, help="generate the contract's modules here and keep them")
    parser.add_argument("scene", type=Path, help="base scene file")
    parser.add_argument("--axis", type=axis_option, action="append", default=[], metavar="PATH=V1,V2,...",
                        help="a sweep axis: numbers, or enum names and other --set values (repeatable)")
    parser.add_argument("--seeds", type=int, help="add the axis seed = 1..N")
    return parser.parse_args()


def main() -> int:
    args = parse_arguments()
    contract = load_contract(args.stubs)
    try:
        sweep = build_sweep(contract, args.scene, args.axis, args.seeds)
    except (OSError, text_format.ParseError, json_format.ParseError) as error:
        sys.exit(f"submit_sweep.py: {args.scene}: {error}")
    if args.tls_ca:
        channel = grpc.secure_channel(args.server, grpc.ssl_channel_credentials(args.tls_ca.read_bytes()))
    else:
        channel = grpc.insecure_channel(args.server)
    metadata = (("authorization", "Bearer " + args.token_file.read_text().strip()),) if args.token_file else ()

    with channel:
        stub = contract.grpc.PipeflowStub(channel)
        request = contract.v1.SubmitSweepRequest(sweep=sweep, request_id=uuid.uuid4().hex)
        try:
            submitted = submit(stub, request, metadata, args.timeout)
            print(f"sweep {submitted.sweep_id}: {submitted.jobs} jobs, {submitted.reused} reused", file=sys.stderr)
            counts = wait_for(stub, contract.v1.WatchRequest(id=submitted.sweep_id), metadata)
            study = stub.GetStudy(contract.v1.GetStudyRequest(sweep_id=submitted.sweep_id),
                                  timeout=args.timeout, metadata=metadata)
        except grpc.RpcError as error:
            sys.exit(f"submit_sweep.py: {error.code().name}: {error.details()} (server {args.server})")
    print_table(study_table(study))
    unsuccessful = submitted.jobs - counts.succeeded
    if unsuccessful:
        print(f"submit_sweep.py: {unsuccessful} of {submitted.jobs} jobs did not succeed", file=sys.stderr)
    return 1 if unsuccessful else 0


if __name__ == "__main__":
    sys.exit(main())
