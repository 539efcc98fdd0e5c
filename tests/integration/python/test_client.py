"""The Python client (client/python/railstab) against the real railstab-server.

Every Client call: submit, watch (and its resume after a cut stream), run with
progress, cancel, jobs, timeseries, pareto, errors. Waits are on job states
and events, never on wall-clock sleeps.
"""
from __future__ import annotations

import json
from pathlib import Path

import pytest

import railstab
from conftest import ServerProcess, example

# A short simulation: 1 s at the default 1 ms, 1001 samples.
SHORT = {"name": "py short", "linear_simulation": {"duration": 1}}
# Two million samples (the default limit): several seconds of loop; fewer
# harmonics keep the (not cancellable) track synthesis short. Cancelled.
LONG = {"name": "py long", "linear_simulation": {"duration": 1999, "track": {"harmonics": 200}}}
# The smallest optimisation: 16 candidates, 4 generations after the initial one.
TINY_OPTIMISATION = {"name": "py tiny optimisation",
                     "optimisation": {"case": {"duration": 1}, "population": 16,
                                      "generations": 4, "seed": 3}}
TIMESERIES_COLUMNS = ["t", "y_w1", "psi_w1", "y_w2", "psi_w2", "y_f", "psi_f", "F_front", "F_rear"]


def assert_contiguous(sequences, first=1):
    assert sequences == list(range(first, first + len(sequences))), sequences


def test_the_package_and_its_generated_stubs_import():
    from railstab.v1 import job_service_pb2, job_service_pb2_grpc

    assert hasattr(job_service_pb2_grpc, "JobServiceStub")
    assert job_service_pb2.JobState.Name(job_service_pb2.SUCCEEDED) == "SUCCEEDED"
    assert callable(railstab.Client)


def test_submit_returns_a_queued_job_and_watch_streams_its_typed_events(client):
    job = client.submit(SHORT)
    assert job.id and job.kind == "linear_simulation" and job.name == "py short"
    assert job.state in ("QUEUED", "RUNNING")

    watch = client.watch(job.id)
    events = list(watch)
    assert_contiguous([e.sequence for e in events])
    assert all(e.job_id == job.id for e in events)
    assert isinstance(events[-1], railstab.StateChange) and events[-1].state == "SUCCEEDED"
    assert watch.state == "SUCCEEDED" and watch.reconnects == 0
    kinds = {type(e) for e in events}
    assert {railstab.StateChange, railstab.Progress, railstab.TimeHistory,
            railstab.SummaryEvent} <= kinds
    history = [e for e in events if isinstance(e, railstab.TimeHistory)]
    assert history[0].columns[:len(TIMESERIES_COLUMNS)] == TIMESERIES_COLUMNS
    assert all(len(row) == len(history[0].columns) for h in history for row in h.rows)

    final = client.get(job.id)
    assert final.state == "SUCCEEDED" and final.done
    assert final.last_sequence == events[-1].sequence
    assert final.summary_kind == "linear_simulation"
    assert {"y_s", "phi_s", "stable", "samples"} <= set(final.summary)
    assert final.summary["samples"] == 1001
    assert "timeseries.csv" in final.result_files
    # A watch from the middle of the history starts exactly there.
    tail = [e.sequence for e in client.watch(job.id, from_sequence=3)]
    assert_contiguous(tail, first=3)
    assert tail[-1] == final.last_sequence


def test_run_with_progress_prints_to_stderr_and_returns_state_and_summary(client, capsys):
    spec_path = example("paper_table1_tau30.json")
    job = client.run(spec_path, progress=True)
    assert job.state == "SUCCEEDED"
    assert job.summary["stable"] is True
    assert 0 < job.summary["y_s"] < 0.1        # m
    assert 0 < job.summary["phi_s"] < 0.1      # rad
    err = capsys.readouterr().err
    assert f"job {job.id} RUNNING" in err and f"job {job.id} SUCCEEDED" in err
    assert "progress" in err
    # The stored spec is the file's.
    stored = client.get(job.id, include_spec=True).spec
    assert stored["linear_simulation"]["speed"] == json.loads(spec_path.read_text())[
        "linear_simulation"]["speed"]

    seen = []
    quiet = client.run(SHORT, progress=seen.append)
    assert quiet.succeeded and isinstance(seen[-1], railstab.StateChange)
    assert capsys.readouterr().err == ""


def test_timeseries_is_a_dataframe_with_every_sample(client):
    job = client.run(example("paper_table1_tau30.json"), progress=False)
    df = client.timeseries(job.id)
    assert list(df.columns[:len(TIMESERIES_COLUMNS)]) == TIMESERIES_COLUMNS
    # 8 s at 1 ms, both ends included.
    assert len(df) == job.summary["samples"] == 8001
    assert df["t"].iloc[0] == 0 and df["t"].iloc[-1] == pytest.approx(8.0)
    assert df["t"].diff().iloc[1:].to_numpy() == pytest.approx(0.001)
    assert df.shape[1] == len(df.columns) and not df.isna().any().any()
    raw = client.fetch(job.id, "timeseries.csv")
    assert len(raw) == job.result_files["timeseries.csv"]


def test_download_writes_every_result_file(client, tmp_path):
    job = client.run(SHORT, progress=False)
    paths = client.download(job.id, tmp_path / "out")
    assert set(paths) == set(job.result_files)
    for name, path in paths.items():
        assert path.stat().st_size == job.result_files[name]
    summary = json.loads(paths["summary.json"].read_text())
    assert summary["y_s"] == pytest.approx(job.summary["y_s"])


def test_delete_removes_a_finished_job(client):
    job = client.run(SHORT, progress=False)
    deleted = client.delete(job.id)
    assert deleted.id == job.id and deleted.state == "SUCCEEDED"
    with pytest.raises(railstab.NotFoundError):
        client.get(job.id)


def test_cancel_stops_a_running_job(client):
    job = client.submit(LONG)
    watch = client.watch(job.id)
    # Running and not ended: a progress event came before any terminal one.
    for event in watch:
        assert not (isinstance(event, railstab.StateChange) and event.terminal), event
        if isinstance(event, railstab.Progress) and event.fraction > 0:
            break
    # Results exist only once the job has finished.
    with pytest.raises(railstab.PreconditionError):
        client.timeseries(job.id)
    assert client.get(job.id).state == "RUNNING"
    cancelled = client.cancel(job.id)
    assert cancelled.id == job.id
    rest = list(watch)
    assert rest[-1].state == "CANCELLED"
    final = client.wait(job.id)
    assert final.state == "CANCELLED" and final.done and not final.succeeded


def test_run_with_check_raises_for_a_job_that_did_not_succeed(client):
    def cancel_once_running(event):
        if isinstance(event, railstab.Progress) and event.fraction > 0 and not cancelled:
            cancelled.append(client.cancel(event.job_id))

    cancelled = []
    with pytest.raises(railstab.JobFailedError) as failed:
        client.run(LONG, progress=cancel_once_running, check=True)
    assert len(cancelled) == 1
    assert failed.value.job.state == "CANCELLED" and failed.value.job.id == cancelled[0].id


def test_jobs_lists_and_filters(client):
    done = client.run(SHORT, progress=False)
    listed = client.jobs()
    ids = [j.id for j in listed]
    assert done.id in ids
    assert [j.created_at for j in listed] == sorted(j.created_at for j in listed)  # oldest first
    succeeded = client.jobs(states=["SUCCEEDED"])
    assert done.id in [j.id for j in succeeded]
    assert all(j.state == "SUCCEEDED" for j in succeeded)
    assert all(j.kind == "linear_simulation" for j in client.jobs(kinds=["linear_simulation"]))
    assert client.jobs(kinds=["linear_analysis"]) == []
    with pytest.raises(ValueError):
        client.jobs(states=["DONE"])


def test_pareto_of_a_tiny_optimisation(client):
    job = client.run(TINY_OPTIMISATION, progress=True)
    assert job.state == "SUCCEEDED" and job.summary_kind == "optimisation"
    front = client.pareto(job.id)
    assert list(front.columns)[:5] == ["kp", "ki", "kd", "y_s", "phi_s"]
    assert "least_damping_ratio" in front.columns
    assert len(front) == job.summary["pareto_points"] > 0
    assert front["y_s"].is_monotonic_increasing
    fronts = list(client.fronts(job.id))
    assert [f.generation for f in fronts] == [0, 1, 2, 3, 4]
    assert fronts[-1].exact_verified and fronts[-1].evaluations == job.summary["evaluations"]
    last = client.pareto(job.id, generation=4)
    assert len(last) == len(front)
    assert last["y_s"].to_numpy() == pytest.approx(front["y_s"].to_numpy(), rel=1e-6)
    generations = client.table(job.id, "generations.csv")
    assert len(generations) == 5 and "hypervolume" in generations.columns


def test_a_bad_spec_raises_the_servers_message_naming_the_field(client):
    with pytest.raises(railstab.SpecError) as bad_value:
        client.submit({"linear_simulation": {"bogie": {"frame_mass": -3}}})
    assert bad_value.value.code == "INVALID_ARGUMENT"
    assert bad_value.value.field == "linear_simulation.bogie.frame_mass"
    assert "linear_simulation.bogie.frame_mass must be > 0" in str(bad_value.value)

    with pytest.raises(railstab.SpecError) as bad_population:
        client.submit({"optimisation": {"population": 10}})
    assert bad_population.value.field == "optimisation.population"
    assert bad_population.value.message == (
        "optimisation.population must be a multiple of 4 and at least 8 (NSGA-II), got 10")

    # An unknown field is refused while parsing, before any call.
    with pytest.raises(railstab.SpecError) as unknown:
        client.submit({"linear_simulation": {"bogie": {"frame_mas": 2328}}})
    assert unknown.value.field == "linear_simulation.bogie.frame_mas"

    with pytest.raises(railstab.LimitError) as limit:
        client.submit({"linear_simulation": {"duration": 1e6}})
    assert limit.value.code == "RESOURCE_EXHAUSTED"

    with pytest.raises(railstab.NotFoundError):
        client.get("no-such-job")
    with pytest.raises(railstab.SpecError):
        client.submit(Path("no/such/spec.json"))


def test_a_watch_cut_by_closing_the_channel_resumes_without_gap_or_duplicate(client):
    job = client.submit(LONG)
    watch = client.watch(job.id)
    sequences = []
    cut_at = None
    for event in watch:
        sequences.append(event.sequence)
        if cut_at is None and isinstance(event, railstab.Progress) and event.fraction > 0:
            # The job is running and has more to say: cut the stream here.
            cut_at = event.sequence
            client.reconnect()
            client.cancel(job.id)
    assert cut_at is not None
    assert watch.reconnects >= 1
    assert watch.duplicates_dropped == 0
    assert_contiguous(sequences)
    assert watch.state == "CANCELLED"
    assert sequences[-1] == client.get(job.id).last_sequence > cut_at


def test_a_watch_resumes_across_a_server_restart(tmp_root):
    """kill -9 mid-optimisation, restart on the same port: the job resumes from
    its checkpoint and the same watch continues where it was cut."""
    server = ServerProcess(tmp_root / "restart", ["--workers", "2"])
    try:
        with railstab.Client(server.address, timeout=30, reconnect_timeout=60) as client:
            spec = {"name": "py resumed optimisation",
                    "optimisation": {"case": {"duration": 60, "track": {"harmonics": 500}},
                                     "population": 16, "generations": 12, "seed": 5}}
            job = client.submit(spec)
            watch = client.watch(job.id)
            events = []
            restarted = False
            for event in watch:
                events.append(event)
                if not restarted and isinstance(event, railstab.ParetoFront) and event.generation == 1:
                    server.restart()  # kill -9, then the same port and data again
                    restarted = True
            assert restarted and watch.reconnects >= 1 and watch.duplicates_dropped == 0
            assert_contiguous([e.sequence for e in events])
            assert watch.state == "SUCCEEDED"
            generations = [e.generation for e in events if isinstance(e, railstab.ParetoFront)]
            assert generations == list(range(0, 13))
            # The kill came while the job ran (11 generations, about 1 s, were
            # left): it went back to QUEUED once and resumed after its checkpoint.
            requeued = [e for e in events if isinstance(e, railstab.StateChange)
                        and e.state == "QUEUED" and e.sequence > 1]
            assert len(requeued) == 1 and "checkpoint" in requeued[0].message
            final = client.get(job.id)
            assert final.summary["complete"] is True and final.summary["generations"] == 12
            assert final.last_sequence == events[-1].sequence
    finally:
        server.kill()


def test_token_auth(tmp_root):
    token_file = tmp_root / "token"
    token_file.write_text("s3cret\n")
    server = ServerProcess(tmp_root / "auth", ["--token-file", str(token_file)])
    try:
        with railstab.Client(server.address) as anonymous:
            with pytest.raises(railstab.AuthenticationError):
                anonymous.jobs()
        with railstab.Client(server.address, token_file=token_file) as authorised:
            assert authorised.run(SHORT, progress=False).succeeded
    finally:
        server.kill()
