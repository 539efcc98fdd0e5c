"""The HTTP side of railstab-server (--http, docs/dashboard.md) on loopback:
/metrics parses as Prometheus text and its numbers move as jobs run; the
JSON API, file downloads and the /events stream agree with the gRPC API;
with a token every route answers 401 without it; a public address needs
--http-public.
"""
from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Dict, Iterator, List, Tuple

import pytest

import railstab
from dashboard_server import (SERVER_BIN, DashboardServer, example, get, sse_events,
                              tiny_optimisation)

# ---- the exposition format -------------------------------------------------

NAME = r"[a-zA-Z_:][a-zA-Z0-9_:]*"
LABEL = r'[a-zA-Z_][a-zA-Z0-9_]*="(?:[^"\\\n]|\\\\|\\"|\\n)*"'
VALUE = r"(?:[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|[+-]Inf|NaN)"
SAMPLE = re.compile(rf"^({NAME})(?:\{{((?:{LABEL})(?:,{LABEL})*)?\}})? ({VALUE})$")
TYPES = {"counter", "gauge", "histogram", "summary", "untyped"}

Samples = Dict[Tuple[str, Tuple[Tuple[str, str], ...]], float]


def parse_exposition(text: str) -> Tuple[Dict[str, str], Samples]:
    """Checks every line and returns ({family: type}, {(name, labels): value}).

    Fails on a malformed line, a sample before (or without) its family's
    TYPE, a TYPE declared twice, a counter or histogram part out of place,
    or a histogram whose buckets are not cumulative up to le="+Inf" = _count.
    """
    assert text.endswith("\n"), "the exposition ends with a newline"
    types: Dict[str, str] = {}
    samples: Samples = {}
    for number, line in enumerate(text.split("\n")[:-1], 1):
        where = f"line {number}: {line!r}"
        if line.startswith("# HELP "):
            assert re.match(rf"^# HELP {NAME} \S", line), where
            continue
        if line.startswith("# TYPE "):
            m = re.match(rf"^# TYPE ({NAME}) (\w+)$", line)
            assert m and m.group(2) in TYPES, where
            assert m.group(1) not in types, f"TYPE twice, {where}"
            types[m.group(1)] = m.group(2)
            continue
        assert not line.startswith("#") and line.strip(), where
        m = SAMPLE.match(line)
        assert m, f"malformed sample, {where}"
        name, labels_text, value = m.groups()
        labels = tuple(sorted(re.findall(r'([a-zA-Z_][a-zA-Z0-9_]*)="((?:[^"\\]|\\.)*)"',
                                         labels_text or "")))
        family = name
        for suffix in ("_bucket", "_sum", "_count"):
            if name.endswith(suffix) and name[: -len(suffix)] in types and \
                    types[name[: -len(suffix)]] == "histogram":
                family = name[: -len(suffix)]
        assert family in types, f"sample without a TYPE before it, {where}"
        if types[family] == "histogram":
            assert name != family, f"a histogram has only _bucket/_sum/_count, {where}"
            assert (name.endswith("_bucket")) == any(k == "le" for k, _ in labels), where
        if types[family] == "counter":
            assert name.endswith("_total"), f"counter names end in _total, {where}"
            assert float(value) >= 0, where
        key = (name, labels)
        assert key not in samples, f"sample twice, {where}"
        samples[key] = float(value)
    # Histograms: cumulative buckets ending at +Inf == _count.
    for family, kind in types.items():
        if kind != "histogram":
            continue
        series: Dict[Tuple, List[Tuple[float, float]]] = {}
        for (name, labels), value in samples.items():
            if name == family + "_bucket":
                rest = tuple(l for l in labels if l[0] != "le")
                le = dict(labels)["le"]
                series.setdefault(rest, []).append((math.inf if le == "+Inf" else float(le), value))
        for rest, buckets in series.items():
            buckets.sort()
            counts = [c for _, c in buckets]
            assert counts == sorted(counts), f"{family}{rest}: buckets not cumulative"
            assert buckets[-1][0] == math.inf, f"{family}{rest}: no le=\"+Inf\" bucket"
            assert samples[(family + "_count", rest)] == buckets[-1][1]
            assert (family + "_sum", rest) in samples
    return types, samples


def value(samples: Samples, name: str, **labels: str) -> float:
    return samples.get((name, tuple(sorted(labels.items()))), 0.0)


def scrape(server: DashboardServer, token=None) -> Samples:
    status, headers, body = get(server.url + "/metrics", token)
    assert status == 200
    assert headers["Content-Type"].startswith("text/plain; version=0.0.4")
    return parse_exposition(body.decode("utf-8"))[1]


def test_parser_rejects_bad_expositions():
    parse_exposition("# HELP a_total x\n# TYPE a_total counter\na_total 1\n")
    for bad in ["a 1\n",                                             # no TYPE
                "# TYPE a gauge\na{x=1} 1\n",                        # unquoted label
                "# TYPE a gauge\na 1 2 3\n",                          # junk
                "# TYPE h histogram\nh_bucket{le=\"1\"} 2\nh_bucket{le=\"+Inf\"} 1\n"
                "h_sum 1\nh_count 1\n"]:                              # not cumulative
        with pytest.raises(AssertionError):
            parse_exposition(bad)


# ---- fixtures --------------------------------------------------------------


@pytest.fixture(scope="module")
def tmp_root() -> Iterator[Path]:
    root = Path(tempfile.mkdtemp(prefix="railstab-it-dashboard-"))
    yield root
    shutil.rmtree(root, ignore_errors=True)


@pytest.fixture(scope="module")
def server(tmp_root: Path) -> Iterator[DashboardServer]:
    process = DashboardServer(tmp_root / "open")
    yield process
    process.stop()


@pytest.fixture(scope="module")
def client(server: DashboardServer) -> Iterator[railstab.Client]:
    with railstab.Client(server.address, timeout=30) as c:
        yield c


# ---- metrics ---------------------------------------------------------------


def test_metrics_move_as_jobs_run(server, client):
    before = scrape(server)
    job = client.submit(example("paper_table1_tau30.json"))
    assert client.wait(job.id).state == "SUCCEEDED"
    opt = client.submit(tiny_optimisation(8, 2))
    assert client.wait(opt.id).state == "SUCCEEDED"
    after = scrape(server)

    lin = dict(kind="linear_simulation")
    assert value(after, "railstab_jobs", state="SUCCEEDED", **lin) == \
        value(before, "railstab_jobs", state="SUCCEEDED", **lin) + 1
    assert value(after, "railstab_jobs", state="RUNNING", **lin) == 0
    for state in ("RUNNING", "SUCCEEDED"):
        assert value(after, "railstab_job_transitions_total", state=state, **lin) == \
            value(before, "railstab_job_transitions_total", state=state, **lin) + 1
    assert value(after, "railstab_job_duration_seconds_count", **lin) == \
        value(before, "railstab_job_duration_seconds_count", **lin) + 1
    assert value(after, "railstab_job_duration_seconds_sum", **lin) > \
        value(before, "railstab_job_duration_seconds_sum", **lin)
    assert value(after, "railstab_job_duration_seconds_count", kind="optimisation") == \
        value(before, "railstab_job_duration_seconds_count", kind="optimisation") + 1
    # 8 candidates, initial population and 2 generations.
    assert value(after, "railstab_optimisation_evaluations_total") >= \
        value(before, "railstab_optimisation_evaluations_total") + 8 * 3
    assert value(after, "railstab_store_commit_seconds_count") > \
        value(before, "railstab_store_commit_seconds_count")
    assert value(after, "railstab_stored_events_total") > value(before, "railstab_stored_events_total")
    assert value(after, "railstab_queue_length") == 0
    assert value(after, "railstab_jobs_running") == 0
    assert value(after, "railstab_http_requests_total") > value(before, "railstab_http_requests_total")


def eventually(predicate, what: str, seconds: float = 20) -> None:
    """Waits for a state the server reaches asynchronously (a stream's end)."""
    deadline = time.monotonic() + seconds
    while not predicate():
        assert time.monotonic() < deadline, what
        time.sleep(0.02)


def test_watchers_are_counted(server, client):
    # A long optimisation, cancelled at the end: its streams stay open.
    job = client.submit(tiny_optimisation(2000, 100))
    try:
        events = sse_events(f"{server.url}/events?job={job.id}&from=1")
        next(events)
        watch = iter(client.watch(job.id, reconnect=False))
        next(watch)
        samples = scrape(server)
        assert value(samples, "railstab_watchers", transport="sse") == 1
        assert value(samples, "railstab_watchers", transport="grpc") == 1
        assert value(samples, "railstab_event_subscribers") == 2
    finally:
        client.cancel(job.id)
    for _ in events:
        pass
    for _ in watch:
        pass
    eventually(lambda: value(scrape(server), "railstab_watchers", transport="sse") == 0,
               "the SSE watcher is gone after its stream ended")
    eventually(lambda: value(scrape(server), "railstab_watchers", transport="grpc") == 0,
               "the gRPC watcher is gone after its stream ended")


# ---- the JSON API and files ------------------------------------------------


def test_api_lists_and_describes_jobs(server, client):
    job = client.submit(example("paper_table1_tau30.json"))
    final = client.wait(job.id)
    status, headers, body = get(server.url + "/api/jobs")
    assert status == 200 and headers["Content-Type"] == "application/json"
    listed = {j["id"]: j for j in json.loads(body)["jobs"]}
    assert listed[job.id]["state"] == "SUCCEEDED"
    assert listed[job.id]["kind"] == "linear_simulation"
    assert listed[job.id]["progress"] == 1

    status, _, body = get(f"{server.url}/api/jobs/{job.id}")
    assert status == 200
    record = json.loads(body)
    assert record["state"] == "SUCCEEDED" and record["summary"]
    names = [f["name"] for f in record["resultFiles"]]
    assert names == list(final.result_files) and "timeseries.csv" in names

    for name in names:
        status, headers, body = get(f"{server.url}/api/jobs/{job.id}/files/{name}")
        assert status == 200
        assert headers["Content-Disposition"] == f'attachment; filename="{name}"'
        assert body == client.fetch(job.id, name)

    assert get(f"{server.url}/api/jobs/nosuchjob")[0] == 404
    assert get(f"{server.url}/api/jobs/{job.id}/files/nosuchfile.csv")[0] == 404
    assert get(f"{server.url}/api/jobs/{job.id}/files/..%2Frailstab.db")[0] == 404
    assert get(f"{server.url}/events?job=nosuchjob")[0] == 404
    assert get(f"{server.url}/events")[0] == 400


def test_events_relay_the_stored_events(server, client):
    job = client.submit(example("paper_table1_tau30.json"))
    client.wait(job.id)
    grpc_events = list(client.watch(job.id))
    messages = list(sse_events(f"{server.url}/events?job={job.id}&from=1"))
    assert messages[-1][0] == "end"
    events = [(int(i), json.loads(d)) for e, i, d in messages if e == "job"]
    sequences = [s for s, _ in events]
    assert sequences == list(range(1, len(sequences) + 1))  # no gap, no duplicate
    assert all(e["sequence"] == str(s) and e["jobId"] == job.id for s, e in events)
    assert len(events) == len(grpc_events)
    assert events[-1][1]["stateChange"]["state"] == "SUCCEEDED"
    assert any("timeHistory" in e for _, e in events)
    # Resume from a sequence number.
    resumed = [int(i) for e, i, _ in sse_events(f"{server.url}/events?job={job.id}&from=4")
               if e == "job"]
    assert resumed == sequences[3:]


def test_a_client_behind_loses_only_droppable_events(tmp_root):
    """--http-stream-buffer 2: a stream more than 2 events behind the store
    drops the oldest time-history/progress events, announces and counts them,
    and delivers every other event in order."""
    server = DashboardServer(tmp_root / "drops", ["--http-stream-buffer", "2"])
    try:
        with railstab.Client(server.address, timeout=30) as c:
            job = c.submit(example("paper_table1_tau30.json"))
            c.wait(job.id)
            stored = {e.sequence: type(e).__name__ for e in c.watch(job.id)}
        messages = list(sse_events(f"{server.url}/events?job={job.id}&from=1"))
        assert messages[-1][0] == "end"
        sent = [int(json.loads(d)["sequence"]) for e, _, d in messages if e == "job"]
        announced = sum(json.loads(d)["count"] for e, _, d in messages if e == "dropped")
        assert sent == sorted(sent)
        lost = set(stored) - set(sent)
        assert announced == len(lost) > 0
        assert {stored[s] for s in lost} <= {"TimeHistory", "Progress"}
        assert sent[-1] == max(stored) and stored[sent[-1]] == "StateChange"
        for s, kind in stored.items():
            if kind not in ("TimeHistory", "Progress"):
                assert s in sent, f"event {s} ({kind}) was dropped"
        samples = parse_exposition(get(f"{server.url}/metrics")[2].decode())[1]
        assert value(samples, "railstab_stream_dropped_events_total", transport="sse") == announced
    finally:
        server.stop()


def test_page_and_static_files(server):
    status, headers, body = get(server.url + "/")
    assert status == 200 and headers["Content-Type"].startswith("text/html")
    assert b'<script type="module" src="app.js">' in body
    status, headers, _ = get(server.url + "/app.js")
    assert status == 200 and "javascript" in headers["Content-Type"]


# ---- auth and the listen address -------------------------------------------


def test_token_is_required_on_every_route(tmp_root):
    token = "dashboard-test-token"
    (tmp_root / "token").write_text(token + "\n")
    server = DashboardServer(tmp_root / "auth", ["--token-file", str(tmp_root / "token")])
    try:
        with railstab.Client(server.address, token=token, timeout=30) as c:
            job = c.submit(example("paper_table1_tau30.json"))
            c.wait(job.id)
        routes = ["/", "/app.js", "/metrics", "/api/jobs", f"/api/jobs/{job.id}",
                  f"/api/jobs/{job.id}/files/summary.json", f"/events?job={job.id}",
                  "/events/jobs"]
        for route in routes:
            assert get(server.url + route)[0] == 401, route
            assert get(server.url + route, token="wrong")[0] == 401, route
            sep = "&" if "?" in route else "?"
            assert get(server.url + route + sep + "token=wrong")[0] == 401, route
        for route in routes[:-2]:
            assert get(server.url + route, token=token)[0] == 200, route
            sep = "&" if "?" in route else "?"
            assert get(server.url + route + sep + "token=" + token)[0] == 200, route
        messages = list(sse_events(f"{server.url}/events?job={job.id}", token=token))
        assert messages[-1][0] == "end"
        samples = scrape(server, token)
        assert value(samples, "railstab_http_unauthorized_total") >= 3 * len(routes)
    finally:
        server.stop()


@pytest.mark.parametrize("address", ["0.0.0.0:0", "192.0.2.1:0", "[::]:0"])
def test_public_address_needs_opt_in(tmp_root, address):
    result = subprocess.run([SERVER_BIN, "--listen", "127.0.0.1:0", "--data",
                             str(tmp_root / "public"), "--http", address],
                            capture_output=True, text=True, timeout=30)
    assert result.returncode != 0
    assert "--http-public" in result.stderr
