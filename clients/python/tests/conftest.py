"""Fixtures: one real ``rrtformer serve`` for the whole run, and clients of it.

The binary is ``$RRTFORMER_BIN`` (default ``target/release/rrtformer``,
relative to the repository root); it runs from the repository root, so it
finds its models, and listens on a free port it prints. ``small_service``
is a second one with a single worker and a single queue place.
"""

import os
import re
import subprocess
import tempfile
import time
import uuid
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

import httpx
import pytest
from support import REPO_ROOT, grid

from rrtformer_client import Client, NotFoundError
from rrtformer_client.models import MapInfo

LISTENING = "rrtformer listening on "


@pytest.fixture(scope="session")
def service() -> Iterator[str]:
    """The base URL of a service started for this test run, stopped (SIGTERM) at its end."""
    with running_service() as url:
        yield url


@pytest.fixture(scope="module")
def small_service() -> Iterator[str]:
    """A service with one worker and one queue place: a batch of more than 2 queries is refused (503)."""
    with running_service("--workers", "1", "--queue-capacity", "1") as url:
        yield url


@contextmanager
def running_service(*args: str) -> Iterator[str]:
    """``$RRTFORMER_BIN serve --addr 127.0.0.1:0 ARGS`` until the block ends: its base URL."""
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
                [str(binary), "serve", "--addr", "127.0.0.1:0", *args],
                cwd=REPO_ROOT,
                env=env,
                stdout=stdout,
                stderr=stderr,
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


@pytest.fixture
def map_id(request: pytest.FixtureRequest) -> str:
    """A map id of this test's own (the service and its map store are shared by every test)."""
    name = re.sub(r"[^A-Za-z0-9._-]+", "-", request.node.name)[:80]
    return f"{name}-{uuid.uuid4().hex[:8]}"


@pytest.fixture
def stored_map(client: Client, map_id: str) -> Iterator[MapInfo]:
    """The walled grid (support.grid(walled=True)) stored under ``map_id``; removed at the end."""
    yield client.put_map(map_id, grid(walled=True))
    try:
        client.delete_map(map_id)
    except NotFoundError:
        pass  # the test removed it
