"""The real railstab-server with --http on loopback, for the dashboard's
tests (test_http.py, browser_test.py): --listen 127.0.0.1:0 and
--http 127.0.0.1:0, both ports read back from --port-file and
--http-port-file (the server writes the HTTP one first).

Environment (set by tests/integration/CMakeLists.txt):
  RAILSTAB_SERVER_BIN  the railstab-server binary
  RAILSTAB_SOURCE_DIR  the source tree (examples/)
  PYTHONPATH           <build>/python, where the build assembles `railstab`
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import time
import urllib.error
import urllib.request
from pathlib import Path
from typing import Dict, Iterator, List, Optional, Tuple

SERVER_BIN = os.environ.get("RAILSTAB_SERVER_BIN", "")
SOURCE_DIR = Path(os.environ.get("RAILSTAB_SOURCE_DIR", Path(__file__).resolve().parents[3]))


def example(name: str) -> Path:
    return SOURCE_DIR / "examples" / name


def tiny_optimisation(population: int = 16, generations: int = 6) -> dict:
    """The paper's optimisation case (8 s, 30 ms delay) at a small size."""
    spec = json.loads(example("paper_optimisation_tau30.json").read_text())
    spec["name"] = f"tiny optimisation {population} x {generations}"
    spec["optimisation"]["population"] = population
    spec["optimisation"]["generations"] = generations
    return spec


class DashboardServer:
    def __init__(self, data_dir: Path, args: Optional[List[str]] = None,
                 http: str = "127.0.0.1:0") -> None:
        if not SERVER_BIN or not os.access(SERVER_BIN, os.X_OK):
            raise RuntimeError(f"RAILSTAB_SERVER_BIN={SERVER_BIN!r} is not an executable")
        data_dir.mkdir(parents=True, exist_ok=True)
        self.data_dir = data_dir
        port_file, http_port_file = data_dir / "port", data_dir / "http-port"
        for f in (port_file, http_port_file):
            f.unlink(missing_ok=True)
        command = [SERVER_BIN, "--listen", "127.0.0.1:0", "--data", str(data_dir),
                   "--port-file", str(port_file), "--http", http,
                   "--http-port-file", str(http_port_file), "--log-level", "warn",
                   "--workers", "2"] + list(args or [])
        self.err_path = data_dir / "server.err"
        with open(data_dir / "server.out", "ab") as out, open(self.err_path, "ab") as err:
            self.process = subprocess.Popen(command, stdout=out, stderr=err)
        # Readiness: the gRPC port file is written last, once both listen.
        deadline = time.monotonic() + 20
        while not (port_file.exists() and port_file.read_text().strip()):
            if self.process.poll() is not None or time.monotonic() > deadline:
                self.stop()
                raise RuntimeError("server did not start: " + self.err_path.read_text())
            time.sleep(0.01)
        self.port = int(port_file.read_text())
        self.http_port = int(http_port_file.read_text())

    @property
    def address(self) -> str:
        return f"127.0.0.1:{self.port}"

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.http_port}"

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()


def get(url: str, token: Optional[str] = None, timeout: float = 30) -> Tuple[int, Dict[str, str], bytes]:
    """GET with an optional bearer token: (status, headers, body); no raise on 4xx/5xx."""
    request = urllib.request.Request(url)
    if token is not None:
        request.add_header("Authorization", f"Bearer {token}")
    try:
        with urllib.request.urlopen(request, timeout=timeout) as response:
            return response.status, dict(response.headers), response.read()
    except urllib.error.HTTPError as e:
        return e.code, dict(e.headers), e.read()


def sse_events(url: str, token: Optional[str] = None, timeout: float = 60) -> Iterator[Tuple[str, str, str]]:
    """The (event, id, data) messages of a server-sent-event stream until it closes."""
    request = urllib.request.Request(url)
    if token is not None:
        request.add_header("Authorization", f"Bearer {token}")
    with urllib.request.urlopen(request, timeout=timeout) as response:
        event, event_id, data = "message", "", []
        for raw in response:
            line = raw.decode("utf-8").rstrip("\n").rstrip("\r")
            if not line:
                if data:
                    yield event, event_id, "\n".join(data)
                event, event_id, data = "message", "", []
            elif line.startswith(":"):
                continue
            else:
                field, _, value = line.partition(":")
                value = value[1:] if value.startswith(" ") else value
                if field == "event":
                    event = value
                elif field == "id":
                    event_id = value
                elif field == "data":
                    data.append(value)
