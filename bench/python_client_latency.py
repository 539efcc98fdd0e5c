#!/usr/bin/python3
"""Python client: submit -> first event latency on loopback (bench/README.md,
"Python client").

Starts railstab-server from BUILD_DIR on a free loopback port with a fresh
data folder, then N times: submit a short linear simulation with
railstab.Client.submit, open railstab.Client.watch on it and take the time
until its first event arrives (one client, one channel, kept open: the
figure a script that submits and follows jobs sees, without process starts).
Each job is then followed to its end before the next is submitted. Prints the
median, 90th percentile and maximum, and the machine's load average.

    /usr/bin/python3 bench/python_client_latency.py [BUILD_DIR] [N]   (build, 20)
"""
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main():
    build = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "build")
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    sys.path.insert(0, os.path.join(build, "python"))
    import railstab  # the package the build generated (docs/python-client.md)

    port = free_port()
    address = f"127.0.0.1:{port}"
    spec = {"name": "latency probe", "linear_simulation": {"duration": 0.2}}
    with tempfile.TemporaryDirectory() as data:
        server = subprocess.Popen(
            [os.path.join(build, "server", "railstab-server"), "--listen", address,
             "--data", data, "--workers", "2"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            with railstab.Client(address) as client:
                deadline = time.monotonic() + 30
                while True:  # the server is up when it answers a list
                    try:
                        client.jobs()
                        break
                    except railstab.UnavailableError:
                        if time.monotonic() > deadline or server.poll() is not None:
                            raise SystemExit("railstab-server did not start")
                        time.sleep(0.05)
                latencies = []
                for _ in range(n + 1):  # the first one warms the channel up
                    t0 = time.perf_counter()
                    job = client.submit(spec)
                    watch = client.watch(job.id)
                    next(iter(watch))  # the first event
                    latencies.append(time.perf_counter() - t0)
                    for _event in watch:
                        pass
                    if watch.state != "SUCCEEDED":
                        raise SystemExit(f"job {job.id} ended {watch.state}")
                latencies = sorted(latencies[1:])
        finally:
            server.terminate()
            server.wait(timeout=30)
    ms = [1e3 * x for x in latencies]
    p90 = ms[min(len(ms) - 1, int(round(0.9 * (len(ms) - 1))))]
    print(f"python client submit -> first event on loopback, {n} jobs: "
          f"median {statistics.median(ms):.2f} ms, p90 {p90:.2f} ms, max {ms[-1]:.2f} ms "
          f"(load average {os.getloadavg()[0]:.2f})")


if __name__ == "__main__":
    main()
