"""The job's side of the job server (:mod:`pipeline.jobserver`): hand the job to a warm child.

``workflow/scripts/stage.py`` calls :func:`run`: the job goes to the server that the local run's
``onstart`` hook started (:func:`submit`), or, with none to take it, runs here
(:func:`pipeline.stages.run_job`). This module imports nothing but the standard library (and the
package's light ``__init__``), so that a served job's own process stays light.
"""

from __future__ import annotations

import os
import pickle
import signal
import socket
import struct
import sys
import time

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
    """Run ``job`` (a Snakemake script's ``snakemake`` object) in a child of the server named by
    :data:`ENV`; its exit status, or None when no server took it (run it here, then)."""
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


def run(job) -> None:
    """Run a Snakemake job's stage: in a child of the job server if there is one, else here; the
    job's process ends with the stage's exit status either way."""
    status = submit(job)
    if status is None:
        from .stages import run_job

        run_job(job)
    elif status:
        raise SystemExit(status)
