"""What the tests of examples/python/ share: the skip rule, commands, failures."""
import importlib.util
import subprocess
import sys
from pathlib import Path
from typing import NoReturn

ROOT = Path(__file__).resolve().parents[2]


def importable(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except ModuleNotFoundError:  # a dotted name whose parent is missing
        return False


def skip(reason: str) -> NoReturn:
    print(f"SKIP: {reason}")
    sys.exit(77)  # the tests' SKIP_RETURN_CODE


def require_modules(*names: str) -> None:
    """Exits as skipped unless every module can be imported by this interpreter."""
    missing = [name for name in names if not importable(name)]
    if missing:
        skip(f"{sys.executable} has no {', '.join(missing)} (deploy/install-deps.sh installs them)")


def check(condition: bool, message: str) -> None:
    if not condition:
        sys.exit(f"FAIL: {message}")


def run(*command, timeout: float = 60, expect_success: bool = True) -> subprocess.CompletedProcess:
    """Runs a command to its end, its output captured as text; a failure unless it exits 0 (as expected)."""
    done = subprocess.run([str(part) for part in command], capture_output=True, text=True, timeout=timeout)
    check((done.returncode == 0) == expect_success,
          f"{' '.join(map(str, command))} exited {done.returncode}\n{done.stdout}{done.stderr}")
    return done
