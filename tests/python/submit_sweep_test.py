#!/usr/bin/env python3
"""examples/python/submit_sweep.py as a user runs it, against a real pipeflow-server with one local
worker, on loopback but secured as off it: TLS and the client token, from deploy/credentials.sh. A sweep
of 2 diameters x 2 seeds runs, and the study it prints has one row per diameter with both runs
succeeded and a positive flux; without the token the server refuses.

    submit_sweep_test.py PIPEFLOW_SERVER

Exit 77 (skipped) where grpcio, protobuf or openssl is not installed (deploy/install-deps.sh installs them).
"""
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from example_test_support import ROOT, check, require_modules, run, skip

SUBMIT_SWEEP = ROOT / "examples" / "python" / "submit_sweep.py"
TINY_SCENE = """# a tiny flow: 23 spheres at Df 3.5, 30 at Df 4; 10 samples
particles { fill_fraction: 0.15 }
pipe { diameter_ratio: 4 length: 0.01 }
run { duration: 0.002 }
measure { sample_interval: 0.0002 }
"""


def start_server(program: str, directory: Path, credentials: Path) -> tuple[subprocess.Popen, str]:
    """The server on a free loopback port with one local worker, and its address once it serves."""
    data, log = directory / "data", directory / "server.log"
    server = subprocess.Popen([program, "--data", data, "--listen", "127.0.0.1:0", "--local-workers", "1",
                               "--tls-cert", credentials / "server.pem", "--tls-key", credentials / "server.key",
                               "--token-file", credentials / "client.token"], stderr=log.open("w"))
    address_file = data / "server.address"
    for _ in range(100):
        if address_file.exists() and address_file.read_text().strip():
            return server, address_file.read_text().strip()
        check(server.poll() is None, f"the server exited: {log.read_text()}")
        time.sleep(0.1)
    server.kill()
    sys.exit(f"FAIL: the server did not start in 10 s: {log.read_text()}")


def check_study(printed: str) -> None:
    header, *rows = printed.splitlines()
    check(re.split(r"\s{2,}", header)[:3] == ["pipe.diameter_ratio", "runs", "succeeded"], f"the header: {header}")
    check(len(rows) == 2, f"{len(rows)} rows, not one per diameter:\n{printed}")
    for row, diameter_ratio in zip(rows, ("3.5", "4")):
        cells = re.split(r"\s{2,}", row)
        check(cells[:3] == [diameter_ratio, "2", "2"], f"the row of Df {diameter_ratio}: {row}")
        check(float(cells[3].split(" ± ")[0]) > 0, f"no flux at Df {diameter_ratio}: {row}")


def main() -> None:
    require_modules("grpc", "google.protobuf")
    if shutil.which("openssl") is None:
        skip("no openssl for deploy/credentials.sh (deploy/install-deps.sh installs it)")
    with tempfile.TemporaryDirectory(prefix="pipeflow-python-test-") as name:
        directory = Path(name)
        credentials = directory / "credentials"
        run(ROOT / "deploy" / "credentials.sh", credentials, "127.0.0.1")
        scene = directory / "tiny.scene"
        scene.write_text(TINY_SCENE)
        server, address = start_server(sys.argv[1], directory, credentials)
        try:
            secure = ["--server", address, "--tls-ca", credentials / "ca.pem"]
            sweep = [scene, "--axis", "pipe.diameter_ratio=3.5,4", "--seeds", "2"]
            done = run(sys.executable, SUBMIT_SWEEP, *secure, "--token-file", credentials / "client.token",
                       "--stubs", directory / "stubs", *sweep)
            check("4 jobs" in done.stderr, f"not 4 jobs: {done.stderr}")
            check_study(done.stdout)
            check((directory / "stubs" / "pipeflow" / "v1" / "service_pb2_grpc.py").exists(), "no stubs kept")
            refused = run(sys.executable, SUBMIT_SWEEP, *secure, *sweep, expect_success=False)
            check("UNAUTHENTICATED" in refused.stderr, f"without the token: {refused.stderr}")
        finally:
            server.terminate()
            server.wait(timeout=10)
    print("PASS: submit_sweep.py against a TLS server with a client token and a local worker")


if __name__ == "__main__":
    main()
