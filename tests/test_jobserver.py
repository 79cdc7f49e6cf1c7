"""The job server (pipeline.jobserver): a job it runs is the job its own process would have run."""

from __future__ import annotations

import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import REPO, copy_workdir, snakemake_command

from pipeline import jobserver
from pipeline.jobclient import PEAK_LINE

#: the snakemake process of a local run, as far as a job goes: the rule's run: block
#: (run_rule(locals())) in a thread that is not the main one; exit 1 when the stage failed
CLIENT = """
import pickle, sys, threading
from pipeline.jobclient import run_rule

with open(sys.argv[1], "rb") as f:
    context = pickle.load(f)
failed = []

def job():
    try:
        run_rule(context)
    except RuntimeError as exc:
        failed.append(exc)

thread = threading.Thread(target=job)
thread.start()
thread.join()
sys.exit(1 if failed else 0)
"""


def _client(job: Path, env_value: str | None) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if k != jobserver.ENV}
    if env_value is not None:
        env[jobserver.ENV] = env_value
        env[jobserver.PREFIX_ENV] = sys.prefix
    return subprocess.Popen(
        [sys.executable, "-c", CLIENT, str(job)], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def _ingest_job(raw: Path, out: Path, log: Path | None = None, rule: str = "ingest") -> Path:
    """An ingest job of session orthogonal's run01 writing to ``out``: the names of its run: block
    as Snakemake gives them, pickled."""
    from snakemake.iocontainers import Namedlist

    out.mkdir(exist_ok=True)
    context = {
        "rule": rule,
        "input": Namedlist(fromdict={"log": str(log or raw / "run01.csv"), "session_yaml": str(raw / "session.yaml")}),
        "output": Namedlist(fromdict={"parsed": str(out / "parsed.parquet")}),
        "params": Namedlist(fromdict={"config": {"signal": {"max_log_records": 1000000}}}),
        "wildcards": Namedlist(fromdict={"session": "orthogonal", "run": "run01"}),
        "threads": 1,
        "log": Namedlist(toclone=[str(out / "job.log")]),
    }
    path = out / f"{rule}.pickle"
    path.write_bytes(pickle.dumps(context, protocol=4))
    return path


def _ran_in_own_process(out: Path) -> bool:
    """The job's log ends with the line only a job in a process of its own writes."""
    lines = (out / "job.log").read_text().splitlines()
    return bool(lines) and lines[-1].startswith(PEAK_LINE)


@pytest.fixture
def server(tmp_path, monkeypatch):
    """A job server of this test process (warmed without kernels: the test config's are not needed)."""
    monkeypatch.delenv(jobserver.ENV, raising=False)
    address = jobserver.start(None, True, str(tmp_path / "server.log"))
    monkeypatch.delenv(jobserver.ENV)
    monkeypatch.delenv(jobserver.PREFIX_ENV)
    yield address
    jobserver.stop(address)
    assert not Path(address.split(":", 1)[1]).parent.exists()


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (Linux /proc)."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def test_a_job_the_server_runs_writes_the_same_bytes_as_its_own_process(small_workflow, tmp_path, server):
    raw = small_workflow / "data" / "raw" / "orthogonal"
    own = _client(_ingest_job(raw, tmp_path / "own"), None)
    served = _client(_ingest_job(raw, tmp_path / "served"), server)
    for proc in (own, served):
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, err
    assert _ran_in_own_process(tmp_path / "own") and not _ran_in_own_process(tmp_path / "served")
    peak = float((tmp_path / "own" / "job.log").read_text().split()[-2])
    assert 20.0 < peak < 1024.0  # [MiB] the job's own process: an interpreter with pandas
    assert (tmp_path / "own" / "parsed.parquet").read_bytes() == (tmp_path / "served" / "parsed.parquet").read_bytes()


def test_a_served_jobs_one_line_error_and_status_reach_its_process(small_workflow, tmp_path, server):
    raw = small_workflow / "data" / "raw" / "orthogonal"
    bad = tmp_path / "run01.csv"
    bad.write_text("")
    for name, env in (("own", None), ("served", server)):
        # a session's bad log: one line on the console, the session quarantined, the job succeeds
        proc = _client(_ingest_job(raw, tmp_path / name, bad), env)
        _, err = proc.communicate(timeout=120)
        assert proc.returncode == 0
        assert f"ingest: {bad}: empty file" in err
        assert "empty file" in (tmp_path / name / "job.log").read_text()
        # a rule with no stage: the traceback and a failed job, whoever runs it
        proc = _client(_ingest_job(raw, tmp_path / name, rule="no_such_rule"), env)
        _, err = proc.communicate(timeout=120)
        assert proc.returncode == 1 and "KeyError: \"no stage named 'no_such_rule'" in err


def test_a_stopped_job_stops_the_child_running_it(small_workflow, tmp_path, server):
    raw = small_workflow / "data" / "raw" / "orthogonal"
    fifo = tmp_path / "run01.csv"
    os.mkfifo(fifo)  # the child blocks reading the log until someone writes it: never
    server_pid = int(server.split(":")[0])
    proc = _client(_ingest_job(raw, tmp_path / "out", fifo), server)
    deadline = time.monotonic() + 60
    while not _children(server_pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    (child,) = _children(server_pid)
    proc.send_signal(signal.SIGTERM)
    proc.communicate(timeout=30)
    assert proc.returncode == -signal.SIGTERM  # no handler in a thread: the process ends, its socket closes
    deadline = time.monotonic() + 10
    while child in _children(server_pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert child not in _children(server_pid)


def test_without_a_server_to_reach_a_job_runs_in_its_own_process(small_workflow, tmp_path):
    raw = small_workflow / "data" / "raw" / "orthogonal"
    gone = subprocess.Popen(["true"])
    gone.wait()
    for n, env in enumerate(("0", f"{gone.pid}:{tmp_path}/no-socket", "nonsense")):
        proc = _client(_ingest_job(raw, tmp_path / str(n)), env)
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 0 and _ran_in_own_process(tmp_path / str(n)), err


def test_a_job_of_another_python_environment_runs_itself(small_workflow, tmp_path, server):
    """A job whose interpreter is not the server's (a conda or container job) never goes to it."""
    job = _ingest_job(small_workflow / "data" / "raw" / "orthogonal", tmp_path / "other")
    env = {**os.environ, jobserver.ENV: server, jobserver.PREFIX_ENV: str(tmp_path / "another-env")}
    proc = subprocess.run([sys.executable, "-c", CLIENT, str(job)], env=env, capture_output=True, text=True)
    assert proc.returncode == 0 and _ran_in_own_process(tmp_path / "other"), proc.stderr


def test_the_server_ends_with_the_process_that_started_it(tmp_path):
    watched = subprocess.Popen(["sleep", "30"])
    server = subprocess.Popen([sys.executable, "-m", "pipeline.jobserver", str(tmp_path), str(watched.pid)])
    deadline = time.monotonic() + 60
    while not (tmp_path / "socket").exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert (tmp_path / "socket").exists() and server.poll() is None
    watched.kill()
    watched.wait()
    assert server.wait(timeout=30) == 0
    assert not tmp_path.exists()  # its folder goes with it, though no hook ran


def test_the_server_loads_cached_kernels_and_leaves_the_others(tmp_path, monkeypatch):
    """Warming never compiles: with an empty kernel cache it says so and goes on."""
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "empty-cache"))
    code = (
        "import sys, time; from pipeline import jobserver; from pipeline.io.config import load_config; "
        f"t = time.perf_counter(); jobserver.preload(load_config({str(REPO / 'config' / 'config.yaml')!r})); "
        "print(time.perf_counter() - t)"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "the model kernels are not all cached" in proc.stderr
    assert not list((tmp_path / "empty-cache").rglob("*.nbc"))  # nothing compiled into it


def test_a_served_job_compiles_what_the_cache_lacks(small_workflow, tmp_path):
    """On a fresh kernel cache (the first run after an install) the server warms no kernel and the
    children compile theirs at the job's thread count: the same model table as the fixture's."""
    work = copy_workdir(small_workflow, tmp_path / "work")
    target = "data/processed/orthogonal/model.parquet"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "fresh-cache")}
    env.pop(jobserver.ENV, None)
    proc = subprocess.run(
        snakemake_command(work, "--forcerun", "model", target), capture_output=True, text=True, env=env
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "not all cached" in (work / ".snakemake" / "r3energy" / "jobserver.log").read_text()
    assert list((tmp_path / "fresh-cache").rglob("*.nbc"))  # the child compiled and cached them
    assert (work / target).read_bytes() == (small_workflow / target).read_bytes()


def test_a_job_gives_up_on_a_server_that_never_answers_and_runs_itself(tmp_path):
    """A server that takes the connection but never forks (stuck warming up): after WAIT_S the job
    runs in its own process, and a child forked later would not run it (it waits for the job's word)."""
    import socket

    path = tmp_path / "socket"
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(str(path))
    listener.listen(4)  # never accepted
    code = (
        "import time; from pipeline import jobclient; jobclient.WAIT_S = 1.0; t = time.monotonic(); "
        "print(jobclient.submit({'rule': 'ingest'}), round(time.monotonic() - t))"
    )
    env = {**os.environ, jobserver.ENV: f"{os.getpid()}:{path}", jobserver.PREFIX_ENV: sys.prefix}
    try:
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60)
        assert out.returncode == 0, out.stderr
        assert out.stdout.split() == ["None", "1"]
        conn, _ = listener.accept()  # what a child forked now would read: the job, then no word to run it
        with conn:
            conn.settimeout(5)
            data = b""
            while chunk := conn.recv(65536):
                data += chunk
            assert data and not data.endswith(b"g")  # the request, and no word to run it
    finally:
        listener.close()


def test_no_place_for_a_server_leaves_the_jobs_to_their_own_processes(tmp_path, monkeypatch):
    """The onstart hook never fails a run: where the server cannot be set up (here its log cannot
    be written) there is none, nothing is left behind, and the jobs run as without one."""
    monkeypatch.delenv(jobserver.ENV, raising=False)
    monkeypatch.setattr(jobserver.tempfile, "tempdir", str(tmp_path))
    (tmp_path / "not-a-folder").write_text("")
    assert jobserver.start(None, True, str(tmp_path / "not-a-folder" / "server.log")) is None
    assert jobserver.ENV not in os.environ
    assert sorted(p.name for p in tmp_path.iterdir()) == ["not-a-folder"]
    assert jobserver.start(None, False, str(tmp_path / "server.log")) is None  # a cluster run: none
    assert jobserver.ENV not in os.environ


def test_a_stale_address_whose_number_a_live_process_took_is_not_waited_for(tmp_path):
    """A server that stopped removed its folder; its number may belong to another process since
    (here this test's): the job runs on its own at once, not after the client's WAIT_S."""
    code = (
        "import time; from pipeline import jobclient; t = time.monotonic(); "
        "print(jobclient.submit({'rule': 'ingest'}), round(time.monotonic() - t, 1))"
    )
    stale = f"{os.getpid()}:{tmp_path / 'gone' / 'socket'}"
    env = {**os.environ, jobserver.ENV: stale, jobserver.PREFIX_ENV: sys.prefix}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60)
    assert out.returncode == 0, out.stderr
    result, seconds = out.stdout.split()
    assert result == "None" and float(seconds) < 1.0
