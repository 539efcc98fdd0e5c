"""The dashboard in a real browser (docs/dashboard.md, "Browser test"):
railstab-server with --http on loopback, a linear simulation and a tiny
optimisation submitted through the Python client, then Debian's headless
chromium driven by playwright-core (browser_test.mjs) opens the page and
waits on its DOM. Screenshots go to $RAILSTAB_ARTIFACTS.

Exit 77 (ctest SKIP_RETURN_CODE) only when chromium or the npm packages are
genuinely absent, with the reason in capitals on stderr.

Environment: as test_http.py, plus RAILSTAB_WEB_NPM_DIR (the build's npm
folder, with package.json and package-lock.json), RAILSTAB_NPM (npm, may be
empty), RAILSTAB_ARTIFACTS (where the screenshots go), RAILSTAB_CHROMIUM
(default /usr/bin/chromium).
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SKIP = 77
GENERATIONS = 100


def skip(reason: str) -> None:
    print(f"\n*** SKIPPED: THE DASHBOARD BROWSER TEST DID NOT RUN: {reason} ***\n", file=sys.stderr)
    sys.exit(SKIP)


def main() -> int:
    chromium = os.environ.get("RAILSTAB_CHROMIUM", "/usr/bin/chromium")
    npm_dir = Path(os.environ["RAILSTAB_WEB_NPM_DIR"])
    npm = os.environ.get("RAILSTAB_NPM") or shutil.which("npm") or ""
    artifacts = Path(os.environ.get("RAILSTAB_ARTIFACTS", "dashboard-artifacts"))
    if not os.access(chromium, os.X_OK):
        skip(f"{chromium} IS NOT INSTALLED (bash scripts/install-deps.sh installs Debian's chromium)")
    node = shutil.which("node")
    if not node:
        skip("NODE.JS IS NOT INSTALLED (bash scripts/install-deps.sh)")
    # The pinned packages (web/package-lock.json), as CI gets them.
    if npm and (npm_dir / "package-lock.json").exists():
        started = time.monotonic()
        result = subprocess.run([npm, "ci", "--no-audit", "--no-fund", "--ignore-scripts"],
                                cwd=npm_dir, capture_output=True, text=True, timeout=600)
        print(f"npm ci: exit {result.returncode} in {time.monotonic() - started:.1f} s", file=sys.stderr)
        if result.returncode != 0:
            print(result.stderr[-2000:], file=sys.stderr)
    if not (npm_dir / "node_modules" / "playwright-core").is_dir():
        skip(f"{npm_dir}/node_modules HAS NO playwright-core (npm missing or offline)")

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import railstab
    from dashboard_server import DashboardServer, example, tiny_optimisation

    artifacts.mkdir(parents=True, exist_ok=True)
    root = Path(tempfile.mkdtemp(prefix="railstab-it-browser-"))
    server = DashboardServer(root / "data")
    try:
        env = dict(os.environ, DASHBOARD_URL=server.url, CHROMIUM=chromium,
                   ARTIFACTS=str(artifacts), GENERATIONS=str(GENERATIONS))
        script = Path(__file__).resolve().parent / "browser_test.mjs"
        # Node resolves ES-module imports from the script's folder upwards:
        # run a copy inside the npm folder.
        runner = npm_dir / "browser_test.mjs"
        shutil.copyfile(script, runner)
        # The page opens first (an empty list); once it says READY the jobs
        # are submitted, so it sees them appear and run.
        node_process = subprocess.Popen([node, str(runner)], env=env, stdin=subprocess.PIPE,
                                        stdout=subprocess.PIPE, text=True)
        assert node_process.stdout is not None and node_process.stdin is not None
        for line in node_process.stdout:
            print(line, end="", flush=True)
            if line.strip() == "READY":
                with railstab.Client(server.address, timeout=30) as client:
                    # The optimisation (64 x 100) takes a few seconds; the 8 s
                    # simulation well under one.
                    optimisation = client.submit(tiny_optimisation(64, GENERATIONS))
                    linear = client.submit(example("paper_table1_tau30.json"))
                node_process.stdin.write(json.dumps({"linear": linear.id,
                                                     "optimisation": optimisation.id}) + "\n")
                node_process.stdin.flush()
        return node_process.wait(timeout=240)
    finally:
        server.stop()
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
