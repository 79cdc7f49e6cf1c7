"""The job's side of the job server (:mod:`pipeline.jobserver`): hand the job to a warm child.

Every rule's ``run:`` block is ``run_rule(locals())`` (:func:`run_rule`). A local run executes it
in a thread of the snakemake process (the default profile's ``force-use-threads``), so a job costs
no interpreter of its own: the job goes to the server that the run's ``onstart`` hook started
(:func:`submit`), or, with none to take it (a cluster job, ``--sdm conda``, the server switched
off), to a process of its own, ``python -m pipeline.jobclient JOB`` started by Snakemake's
``shell()`` with the rule's software deployment (:func:`main`). The stage never runs in
Snakemake's process. This module imports nothing but the standard library (and the package's
light ``__init__``).
"""

from __future__ import annotations

import os
import pickle
import signal
import socket
import struct
import sys
import tempfile
import threading
import time
from types import SimpleNamespace

#: the environment variable naming the server to jobs (``<pid>:<socket path>``), or ``0``: off
ENV = "R3ENERGY_JOBSERVER"
#: the Python environment (``sys.prefix``) of the server: a job of another one runs itself
PREFIX_ENV = "R3ENERGY_JOBSERVER_PREFIX"
#: how long a job waits for a server that is still warming up before it runs on its own [s]
WAIT_S = 120.0
_HEADER = struct.Struct("!Q")
_INT = struct.Struct("!i")
#: the job's word to its child, once it waits for the status: run
_GO = b"g"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process took the number
        return False
    return True


def _recv_exact(conn: socket.socket, n: int) -> bytes | None:
    buf = b""
    while len(buf) < n:
        chunk = conn.recv(n - len(buf))
        if not chunk:
            return None
        buf += chunk
    return buf


def _connect(address: str) -> socket.socket | None:
    """A connection to the server named by ``address``, or None when there is none to reach."""
    pid, _, path = address.partition(":")
    if not pid.isdigit() or not path:
        return None
    folder = os.path.dirname(path)
    deadline = time.monotonic() + WAIT_S
    while True:
        sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        try:
            sock.connect(path)
            sock.settimeout(max(0.1, deadline - time.monotonic()))  # for the child's number, below
            return sock
        except (FileNotFoundError, ConnectionRefusedError):
            sock.close()
            # the server's folder is made before it is named and removed when it stops: without
            # it the address is stale, whatever process took the number since (no wait)
            if time.monotonic() > deadline or not os.path.isdir(folder) or not _alive(int(pid)):
                return None
            time.sleep(0.02)
        except OSError:
            sock.close()
            return None


def submit(job) -> int | None:
    """Run ``job`` (:func:`job_of`) in a child of the server named by :data:`ENV`; its exit
    status, or None when no server took it (then it runs in a process of its own)."""
    address = os.environ.get(ENV, "")
    if address in ("", "0") or os.environ.get(PREFIX_ENV) != sys.prefix:
        return None  # none, or one of another Python environment (a conda or container job)
    sock = _connect(address)
    if sock is None:
        return None
    env = {k: v for k, v in os.environ.items() if k != ENV}
    payload = pickle.dumps({"cwd": os.getcwd(), "env": env, "job": job}, protocol=pickle.HIGHEST_PROTOCOL)
    with sock:
        sys.stdout.flush()
        sys.stderr.flush()
        try:
            sock.sendall(_HEADER.pack(len(payload)) + payload)
            reply = _recv_exact(sock, _INT.size)  # a server still warming after WAIT_S: TimeoutError
        except OSError:
            return None
        if reply is None:  # the server went away before it forked: nothing ran
            return None
        child = _INT.unpack(reply)[0]

        def forward(signum, _frame):  # stop the child and its workers with the job
            try:
                os.killpg(child, signum)
            except ProcessLookupError:  # not yet in its own group (it just took the word)
                try:
                    os.kill(child, signum)
                except ProcessLookupError:
                    pass
            raise SystemExit(128 + signum)

        if threading.current_thread() is threading.main_thread():  # a job's process of its own
            for signum in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
                signal.signal(signum, forward)
        sock.settimeout(None)
        try:  # the child runs the job only on this word, which brings it this process's stdout and
            # stderr: a job given up above never runs twice, and holds no stream of its process open
            socket.send_fds(sock, [_GO], [1, 2])
        except OSError:
            return None
        status = _recv_exact(sock, _INT.size)
    if status is None:
        print(f"r3energy: the job's process {child} on the job server ended without a status", file=sys.stderr)
        return 1
    return _INT.unpack(status)[0]


#: what Snakemake's ``shell()`` reads of a rule's ``run:`` block to run a command in the rule's
#: software deployment (conda environment, container, modules) and log it as the job's
SHELL_CONTEXT = (
    "jobid",
    "threads",
    "resources",
    "conda_env",
    "conda_base_path",
    "container_img",
    "singularity_args",
    "env_modules",
    "shadow_dir",
    "runtime_paths",
)
#: the job's log line that says it ran in a process of its own, with that process's peak memory
PEAK_LINE = "r3energy: own process, peak memory"


def job_of(context: dict) -> SimpleNamespace:
    """The job of a ``run:`` block's names (rule, input, output, params, wildcards, threads, log)
    in plain types: named files and params as attributes, wildcards a dict, the log a list."""

    def named(values):
        return SimpleNamespace(**{k: v if isinstance(v, str) else list(v) for k, v in values.items()})

    return SimpleNamespace(
        rule=str(context["rule"]),
        input=named(context["input"]),
        output=named(context["output"]),
        params=SimpleNamespace(**dict(context["params"].items())),
        wildcards={k: str(v) for k, v in context["wildcards"].items()},
        threads=int(context["threads"]),
        log=[str(p) for p in context["log"]],
    )


def run_rule(context: dict) -> None:
    """A rule's ``run:`` block, ``run_rule(locals())``: its stage in a child of the job server, or
    with none to take it in a process of its own (see the module); a failed stage fails the job."""
    job = job_of(context)
    status = submit(job)
    if status is None:
        status = _own_process(job, context)
    if status:
        raise RuntimeError(f"{job.rule}: the stage failed (exit status {status}); its log: {job.log[0]}")


def _own_process(job, context: dict) -> int:
    """Run ``job`` in ``python -m pipeline.jobclient`` through Snakemake's ``shell()`` (with the
    rule's deployment); its exit status."""
    import shlex
    import subprocess

    from snakemake.shell import shell

    fd, path = tempfile.mkstemp(prefix="r3energy-job-", suffix=".pickle")
    try:
        with os.fdopen(fd, "wb") as f:
            pickle.dump(job, f, protocol=pickle.HIGHEST_PROTOCOL)
        # the environment's own python under a deployment, else this one; braces doubled: shell() formats
        python = "python" if context.get("conda_env") or context.get("container_img") else sys.executable
        command = f"{shlex.quote(python)} -m pipeline.jobclient {shlex.quote(path)}"
        shell(command.replace("{", "{{").replace("}", "}}"), **{k: context[k] for k in SHELL_CONTEXT if k in context})
        return 0
    except subprocess.CalledProcessError as exc:
        return exc.returncode or 1
    finally:
        os.unlink(path)


def main(argv: list[str]) -> None:
    """``python -m pipeline.jobclient JOB``: run the pickled job (:func:`job_of`) in this process;
    its log ends with this process's peak memory (:data:`PEAK_LINE`)."""
    import resource

    from .stages import run_job

    with open(argv[0], "rb") as f:
        job = pickle.load(f)
    try:
        run_job(job)
    finally:
        peak_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        with open(job.log[0], "a") as log:
            print(f"{PEAK_LINE} {peak_mib:.1f} MiB", file=log)


if __name__ == "__main__":
    main(sys.argv[1:])
