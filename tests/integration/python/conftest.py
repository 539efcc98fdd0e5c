"""Fixtures of the Python client's integration test: the real railstab-server
on a free loopback port, as the C++ harness starts it (tests/integration/
harness.cc): --listen 127.0.0.1:0, the port read back from --port-file.

Environment (set by tests/integration/CMakeLists.txt):
  RAILSTAB_SERVER_BIN  the railstab-server binary
  RAILSTAB_SOURCE_DIR  the source tree (examples/)
  PYTHONPATH           <build>/python, where the build assembles `railstab`
"""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Iterator, List, Optional

import pytest

import railstab

SERVER_BIN = os.environ.get("RAILSTAB_SERVER_BIN", "")
SOURCE_DIR = Path(os.environ.get("RAILSTAB_SOURCE_DIR", Path(__file__).resolve().parents[3]))


class ServerProcess:
    """railstab-server on 127.0.0.1 with its own data folder.

    ``port=0`` picks a free port; ``restart`` (after ``kill``) listens on the
    same port again, so a client's address stays valid.
    """

    def __init__(self, data_dir: Path, args: Optional[List[str]] = None) -> None:
        if not SERVER_BIN or not os.access(SERVER_BIN, os.X_OK):
            raise RuntimeError(f"RAILSTAB_SERVER_BIN={SERVER_BIN!r} is not an executable")
        self.data_dir = data_dir
        self.args = list(args or [])
        self.port = 0
        self.process: Optional[subprocess.Popen] = None
        self._start()

    @property
    def address(self) -> str:
        return f"127.0.0.1:{self.port}"

    def _start(self) -> None:
        self.data_dir.mkdir(parents=True, exist_ok=True)
        port_file = self.data_dir / "port"
        port_file.unlink(missing_ok=True)
        command = [SERVER_BIN, "--listen", f"127.0.0.1:{self.port}", "--data", str(self.data_dir),
                   "--port-file", str(port_file), "--log-level", "warn"] + self.args
        with open(self.data_dir / "server.out", "ab") as out, \
                open(self.data_dir / "server.err", "ab") as err:
            self.process = subprocess.Popen(command, stdout=out, stderr=err)
        # Readiness: the server writes the port file once it listens.
        deadline = time.monotonic() + 20
        while True:
            text = port_file.read_text().strip() if port_file.exists() else ""
            if text:
                self.port = int(text)
                return
            if self.process.poll() is not None or time.monotonic() > deadline:
                self.kill()
                raise RuntimeError("server did not start: " + (self.data_dir / "server.err").read_text())
            time.sleep(0.01)

    def kill(self) -> None:
        """kill -9 and wait."""
        if self.process is not None and self.process.poll() is None:
            self.process.send_signal(signal.SIGKILL)
            self.process.wait(timeout=10)

    def restart(self) -> None:
        """Starts the server again on the same port and data (after kill)."""
        self.kill()
        self._start()


@pytest.fixture(scope="session")
def tmp_root() -> Iterator[Path]:
    root = Path(tempfile.mkdtemp(prefix=f"railstab-it-python-{os.getpid()}-"))
    yield root
    shutil.rmtree(root, ignore_errors=True)


@pytest.fixture(scope="module")
def server(tmp_root: Path, request) -> Iterator[ServerProcess]:
    process = ServerProcess(tmp_root / request.module.__name__, ["--workers", "2"])
    yield process
    process.kill()


@pytest.fixture()
def client(server: ServerProcess) -> Iterator[railstab.Client]:
    with railstab.Client(server.address, timeout=30) as c:
        yield c


def example(name: str) -> Path:
    return SOURCE_DIR / "examples" / name
