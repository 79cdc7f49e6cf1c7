"""A warm process that runs the workflow's jobs by fork: a job starts in milliseconds, not seconds.

Every job of a local ``snakemake`` run is a new Python process that imports pandas, pyarrow,
scipy, matplotlib and loads its numba kernels from the disk cache before it reads a byte: 0.5 s
for the lightest job, 1–2 s for one that models or draws, most of the work of the workflow's
150 small jobs. For a local run the workflow's ``onstart`` hook starts one server
(:func:`start`); it imports all of that once and loads the kernels the disk cache holds (it never
compiles: a kernel not cached yet is compiled by the first job that needs it, as without the
server), and then forks a child per job. The job's ``run:`` block, in a thread of the snakemake
process (:func:`pipeline.jobclient.run_rule`), sends the server the job, working directory,
environment and its stdout and stderr (:func:`pipeline.jobclient.submit`) and waits for the
child's status. The child runs :func:`pipeline.stages.run_job` exactly as a process of the job's
own would have (same files, same log, same one-line errors, same bytes).

Bounded and private: the socket sits in a fresh 0700 folder and the server serves only its own
user (``SO_PEERCRED``); it exits with the snakemake process that started it (checked every
second) or when told (``onsuccess``/``onerror``), and stops the children still running then; a
child whose job's connection closed (the snakemake process ended) stops itself and its workers.
Whatever goes wrong before a child starts (no server, one still warming for more than
:data:`pipeline.jobclient.WAIT_S`, one gone) makes the job run in a process of its own.
Cluster jobs never use it: the hook starts it only for local execution without a software
deployment (``--sdm conda``/``apptainer`` jobs run their own interpreter), and a job whose Python
environment is not the server's runs itself. ``R3ENERGY_JOBSERVER=0`` switches it off.

No kernel of the package uses a numba threading layer (OpenMP's cannot live in a process that
forks): the sweep kernel runs on Python threads of its own, stopped before any fork
(:mod:`pipeline.model.sweep_kernel`), so the server loads every kernel group the cache holds.
"""

from __future__ import annotations

import json
import os
import pickle
import select
import signal
import socket
import struct
import sys
import tempfile
import threading
import time
from pathlib import Path

from .jobclient import _GO, _HEADER, _INT, ENV, PREFIX_ENV, _alive, _recv_exact


def _exit_status(exc: SystemExit) -> int:
    code = exc.code
    if code is None:
        return 0
    if isinstance(code, int):
        return code
    print(code, file=sys.stderr)
    return 1


def _run_child(conn: socket.socket) -> int:
    """In a forked child: read the job, become it (directory, environment, stdout/stderr), run it."""
    header = _recv_exact(conn, _HEADER.size)
    body = _recv_exact(conn, _HEADER.unpack(header)[0]) if header else None
    if body is None:
        return 1
    request = pickle.loads(body)
    conn.sendall(_INT.pack(os.getpid()))
    # the job's word to run, with its stdout and stderr; none: it gave up waiting (or vanished) and
    # runs the job itself
    word, fds, _, _ = socket.recv_fds(conn, len(_GO), 2)
    if word != _GO or len(fds) != 2:
        return 1
    for signum in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        signal.signal(signum, signal.SIG_DFL)
    os.setpgid(0, 0)  # its own group: the job's process stops it and its workers together
    os.dup2(fds[0], 1)
    os.dup2(fds[1], 2)
    for fd in fds:
        os.close(fd)
    os.chdir(request["cwd"])
    os.environ.clear()
    os.environ.update(request["env"])
    done = threading.Event()

    def watch():  # the job's process vanished (killed outright): stop this job
        if conn.recv(1) == b"" and not done.is_set():
            os.killpg(0, signal.SIGTERM)

    threading.Thread(target=watch, daemon=True).start()
    from .stages import run_job

    try:
        run_job(request["job"])
        code = 0
    except SystemExit as exc:
        code = _exit_status(exc)
    except BaseException:  # noqa: BLE001 - what the job's own process would print, then fail
        import traceback

        traceback.print_exc()
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    done.set()
    conn.sendall(_INT.pack(code))
    return code


def _serve_forked(conn: socket.socket, listener: socket.socket) -> None:
    listener.close()
    code = 1
    try:
        code = _run_child(conn)
    finally:
        os._exit(code)


def _peer_uid(conn: socket.socket) -> int:
    creds = conn.getsockopt(socket.SOL_SOCKET, socket.SO_PEERCRED, struct.calcsize("3i"))
    return struct.unpack("3i", creds)[1]


#: what every job needs before the server forks the first: the stage machinery and the tables
_FIRST = ("pandas", "pyarrow.parquet", "snakemake.iocontainers", "jsonschema", "pipeline.stages", "pipeline.io.parquet")
#: modules the stages import inside their functions (the package's modules are imported whole)
_LAZY = ("scipy.signal", "scipy.optimize", "scipy.interpolate")


def warm_steps(config: dict | None = None, out=sys.stderr):
    """The server's warm-up, one short step per iteration (a module imported, a kernel group
    loaded), in the order a run's first jobs need them: the first step imports :data:`_FIRST`;
    the server forks the jobs that arrive between the others. The numba kernels are loaded only
    from the disk cache (never compiled; with a ``config``, on :func:`compile_group`'s samples)."""
    import importlib
    import pkgutil

    for name in _FIRST:
        importlib.import_module(name)
    yield
    import pipeline

    for name in _LAZY:
        importlib.import_module(name)
        yield
    skip = ("pipeline.bench", "pipeline.cli", "pipeline.jobserver", "pipeline.report")
    for mod in pkgutil.walk_packages(pipeline.__path__, "pipeline."):
        if not mod.name.startswith(skip):
            importlib.import_module(mod.name)
            yield
    if config is not None:
        yield from _kernel_steps(config, out)
    import matplotlib

    matplotlib.use("Agg")
    for name in ("matplotlib.pyplot", "pipeline.report.build", "pipeline.report.figures", "pipeline.report.render"):
        importlib.import_module(name)
        yield


def _kernel_steps(config: dict, out):
    """Load each kernel group of ``pipeline compile`` from the disk cache, a step each."""
    from numba.core import event

    from .bench.compile import compile_group

    class NoCompile(event.Listener):  # a kernel the cache does not hold is left to the jobs
        def on_start(self, event):
            raise LookupError("not cached")

        def on_end(self, event):
            pass

    for group in ("rig", "model", "sweep"):
        try:
            with event.install_listener("numba:compile", NoCompile()):
                compile_group(config, group)
        except LookupError:
            print(f"r3energy job server: the {group} kernels are not all cached; jobs compile them", file=out)
        except Exception as exc:  # noqa: BLE001 - warming is an optimisation: never fatal
            print(f"r3energy job server: kernels of {group} not loaded ({exc})", file=out)
        yield


def preload(config: dict | None = None, out=sys.stderr) -> None:
    """The whole warm-up at once (:func:`warm_steps`)."""
    for _ in warm_steps(config, out):
        pass


def serve(path: str, watch_pid: int, config: dict | None = None) -> None:
    """Listen at ``path`` and fork a child per job until ``watch_pid`` ends or SIGTERM, warming up
    (:func:`warm_steps`) whenever no job waits."""
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(path)
    listener.listen(128)

    def stop(_signum, _frame):
        raise SystemExit(0)

    signal.signal(signal.SIGTERM, stop)
    children: set[int] = set()
    try:
        steps = warm_steps(config)
        next(steps)  # what every job needs, before the first is forked
        warming = True
        uid = os.getuid()
        while _alive(watch_pid):
            while True:  # reap the children that ended
                try:
                    pid = os.waitpid(-1, os.WNOHANG)[0]
                except ChildProcessError:
                    break
                if pid == 0:
                    break
                children.discard(pid)
            # a job waiting is forked at once; while none is, the warm-up goes on a step at a time
            if not select.select([listener], [], [], 0.0 if warming else 1.0)[0]:
                try:
                    warming = warming and next(steps, StopIteration) is not StopIteration
                except Exception as exc:  # noqa: BLE001 - warming is an optimisation: jobs import the rest
                    print(f"r3energy job server: warm-up stopped ({exc})", file=sys.stderr)
                    warming = False
                continue
            conn, _ = listener.accept()
            if _peer_uid(conn) != uid:
                conn.close()
                continue
            sys.stdout.flush()  # nothing of the server's own output may reach a job's streams
            sys.stderr.flush()
            pid = os.fork()
            if pid == 0:
                _serve_forked(conn, listener)
            children.add(pid)
            conn.close()
    finally:
        listener.close()
        for pid in children:  # the run stopped (or was stopped): so do its jobs, with their workers
            for kill in (os.killpg, os.kill):
                try:
                    kill(pid, signal.SIGTERM)
                    break
                except (ProcessLookupError, PermissionError):
                    continue
        Path(path).unlink(missing_ok=True)


def start(config: dict, local: bool, log_path: str) -> str | None:
    """Start a server for this (snakemake) process and name it to its jobs through :data:`ENV`;
    the address, or None when switched off or not a local run. Returns at once: jobs wait for the
    server to warm up (or run on their own after :data:`pipeline.jobclient.WAIT_S`). The server
    writes ``log_path``."""
    import shutil
    import subprocess

    if not local or os.environ.get(ENV) == "0" or not hasattr(os, "fork"):
        return None
    env = dict(os.environ)
    env.pop(ENV, None)
    folder = None
    try:
        Path(log_path).parent.mkdir(parents=True, exist_ok=True)
        with open(log_path, "w") as log:
            folder = Path(tempfile.mkdtemp(prefix="r3energy-jobs-"))  # 0700, a short path for the socket
            (folder / "config.json").write_text(json.dumps(config, default=str))
            proc = subprocess.Popen(
                [sys.executable, "-m", "pipeline.jobserver", str(folder), str(os.getpid())],
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=log,
                env=env,
                start_new_session=True,
            )
    except OSError as exc:  # no server: every job runs in its own process, as without one
        if folder is not None:
            shutil.rmtree(folder, ignore_errors=True)
        print(f"r3energy: no job server ({exc}); the jobs run in their own processes", file=sys.stderr)
        return None
    address = f"{proc.pid}:{folder / 'socket'}"
    os.environ[ENV] = address
    os.environ[PREFIX_ENV] = sys.prefix
    return address


def stop(address: str | None = None) -> None:
    """Stop the server named by ``address`` (default: :data:`ENV`) and remove its folder."""
    import shutil

    address = address or os.environ.pop(ENV, "")
    os.environ.pop(PREFIX_ENV, None)
    pid, _, path = address.partition(":")
    if not pid.isdigit() or not path:
        return
    try:
        os.kill(int(pid), signal.SIGTERM)
        for _ in range(100):
            if os.waitpid(int(pid), os.WNOHANG)[0]:
                break
            time.sleep(0.02)
    except (ProcessLookupError, ChildProcessError):
        pass
    shutil.rmtree(Path(path).parent, ignore_errors=True)


def main(argv: list[str]) -> None:
    """``python -m pipeline.jobserver FOLDER PID``: serve at FOLDER/socket while PID lives, then
    remove FOLDER (the server's own: also when the snakemake process was killed and no hook ran)."""
    import shutil

    folder, watch_pid = Path(argv[0]), int(argv[1])
    config_file = folder / "config.json"
    config = json.loads(config_file.read_text()) if config_file.exists() else None
    code = 1
    try:
        serve(str(folder / "socket"), watch_pid, config)
        code = 0
    except SystemExit as exc:  # SIGTERM: stop() of the run's hook
        code = _exit_status(exc)
    except BaseException:  # noqa: BLE001 - said in the server's log, then the exit status
        import traceback

        traceback.print_exc()
    finally:
        shutil.rmtree(folder, ignore_errors=True)
        sys.stdout.flush()
        sys.stderr.flush()
        # no interpreter teardown (numba, LLVM, matplotlib: 0.3-0.4 s the run's hook would wait)
        os._exit(code)


if __name__ == "__main__":
    main(sys.argv[1:])
