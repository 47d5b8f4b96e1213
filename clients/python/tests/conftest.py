"""Fixtures: one real ``rrtformer serve`` for the whole run, and clients of it.

The binary is ``$RRTFORMER_BIN`` (default ``target/release/rrtformer``,
relative to the repository root); it runs from the repository root, so it
finds its models, and listens on a free port it prints.
"""

import os
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Iterator

import httpx
import pytest
from support import REPO_ROOT

from rrtformer_client import Client

LISTENING = "rrtformer listening on "


@pytest.fixture(scope="session")
def service() -> Iterator[str]:
    """The base URL of a service started for this test run, stopped (SIGTERM) at its end."""
    binary = Path(os.environ.get("RRTFORMER_BIN", "target/release/rrtformer"))
    binary = binary if binary.is_absolute() else REPO_ROOT / binary
    if not binary.is_file():
        pytest.fail(f"no service binary at {binary}: build it (cargo build --release) or set RRTFORMER_BIN")
    # The service refuses unknown RRTFORMER_* variables, and RRTFORMER_BIN is ours.
    env = {name: value for name, value in os.environ.items() if name != "RRTFORMER_BIN"}
    with tempfile.TemporaryDirectory() as logs:
        out, err = Path(logs, "stdout"), Path(logs, "stderr")
        with out.open("w") as stdout, err.open("w") as stderr:
            process = subprocess.Popen(
                [str(binary), "serve", "--addr", "127.0.0.1:0"], cwd=REPO_ROOT, env=env, stdout=stdout, stderr=stderr
            )
        try:
            url = _wait_until_ready(process, out, err)
            yield url
        finally:
            process.terminate()
            try:
                process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def _wait_until_ready(process: "subprocess.Popen[bytes]", out: Path, err: Path, timeout: float = 60.0) -> str:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process.poll() is not None:
            pytest.fail(f"the service exited with {process.returncode}:\n{err.read_text()}")
        line = next((line for line in out.read_text().splitlines() if line.startswith(LISTENING)), None)
        if line is not None:
            url = line[len(LISTENING):].strip()
            try:
                if httpx.get(f"{url}/readyz").status_code == 200:
                    return url
            except httpx.TransportError:
                pass
        time.sleep(0.05)
    pytest.fail(f"the service was not ready within {timeout} s:\n{err.read_text()}")


@pytest.fixture
def client(service: str) -> Iterator[Client]:
    with Client(service) as client:
        yield client
