"""Reading a file in a child process of its own (docs/limits.md "Model readers").

A model reader is third-party code fed with a stranger's file: an IFC whose placements
form a cycle crashed the IFC library with a segmentation fault, and expansion bombs
(instanced nodes, boolean chains, fine sweeps) ran past any time or memory budget; and
parsing a big project or plan file holds the interpreter for seconds, which in the app
stalled every browser's session. So ``run_isolated`` runs a reader in a child process with
its own address space limit and a wall-clock limit, and takes back plain data:

- a crash (a signal), the memory limit (MemoryError) or the time limit becomes one
  InputError line naming the file and the limit; a child past its time is killed with
  SIGKILL at once (the IFC library ignores SIGTERM);
- the caller never parses the file itself, so one bad file cannot take a server (and the
  other browsers' sessions) down or hold it up;
- the child hands its value back pickled into a file in memory (/dev/shm, removed at
  once): ``load_mesh_isolated`` a mesh as two numpy arrays, rebuilt into a Trimesh here,
  and the LoadedMesh's other fields as they are; the project and plan readers their
  designs and plans (planner/files/project.py, planner/plan_checks.py); progress
  messages of the reader (IFC: classes, storeys, elements done) are passed on to
  ``progress`` (called with the reader's own arguments) while it works.

The child is forked from this process when it runs a single thread (the command line:
nothing to set up, a few ms), else from a fork server that is started once with the
readers imported (the app: a multi-threaded server must not fork itself).
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import multiprocessing
import os
import pickle
import resource
import signal
import tempfile
import threading
import time
from collections.abc import Callable

import numpy as np

from chainfold.planner import limits
from chainfold.planner.errors import InputError

__all__ = ["load_mesh_isolated", "release_freed_memory", "run_isolated"]

#: How often the parent looks at the child while it waits (s).
POLL_S = 0.05

#: What the fork server imports once, so that its children start with the readers loaded
#: (jsonschema, which the plan checks import when they run, alone took a child 0.18 s).
PRELOAD = [
    "chainfold.planner.files.meshes",
    "chainfold.planner.files.project",
    "chainfold.planner.plan_checks",
    "jsonschema",
]


def run_isolated(
    target: Callable,
    *args,
    name: str,
    reader: str = "file reader",
    progress: Callable[..., None] | None = None,
    start_method: str | None = None,
    **kwargs,
):
    """``target(*args, **kwargs)`` in a child process; its value back (the module doc).

    ``target`` is a module-level function (a fork server imports it by name) returning
    plain data: numbers, strings, numpy arrays, dataclasses of them. It is passed
    ``progress=`` (a function sending its arguments to ``progress`` here) when it takes
    one. ``name`` (the file) and ``reader`` ("model reader") word the refusals. The limits
    are limits.LOAD_MEMORY (the child's address space) and limits.LOAD_SECONDS (its
    wall-clock time); each refusal is an InputError naming the file and the limit.
    ``start_method`` ("fork" or "forkserver") overrides the choice of ``_context``.
    """
    memory = limits.LOAD_MEMORY.value()
    seconds = limits.LOAD_SECONDS.value()
    context = _context() if start_method is None else multiprocessing.get_context(start_method)
    receive, send = context.Pipe(duplex=False)
    fd, result = tempfile.mkstemp(prefix="chainfold-read-", suffix=".pickle", dir=_memory_dir())
    os.close(fd)
    job = _Job(target, args, kwargs, name, reader, memory, seconds, _limit_settings(), result)
    child = context.Process(
        target=_child, args=(send, job), name=f"chainfold {reader}", daemon=True
    )
    try:
        child.start()
        send.close()
        return _collect(child, receive, job, progress)
    finally:
        receive.close()
        if child.pid is not None:  # started (a fork that failed raised OSError: one line)
            _kill(child)
            child.join()
        with contextlib.suppress(OSError):
            os.unlink(result)
        release_freed_memory()


def release_freed_memory() -> None:
    """Hand the memory this process has freed back to the system (glibc's malloc_trim).

    A file read frees what it was given and what it unpickled into, and an upload the parts
    it arrived in; glibc keeps such memory in its arenas (a threaded server has one per
    thread), so after six 66 MB uploads in parallel the app's server stayed 266 MB larger
    than what it still used. Called after every read; a few ms; nothing where there is no
    glibc."""
    trim = _malloc_trim()
    if trim is not None:
        trim(0)


@functools.cache
def _malloc_trim():
    """glibc's malloc_trim, or None (another C library)."""
    import ctypes

    try:
        return ctypes.CDLL(None).malloc_trim  # this process's own symbols: its C library
    except (OSError, AttributeError):
        return None


def load_mesh_isolated(
    path_or_bytes,
    *,
    progress: Callable[..., None] | None = None,
    start_method: str | None = None,
    **options,
):
    """``meshes.load_mesh(path_or_bytes, **options)`` in a child process (the module doc):
    ``run_isolated`` of the reader, the mesh handed back as its two arrays."""
    import trimesh  # noqa: F401  (imported once, before the fork: the child inherits it and
    # the parent needs it to rebuild the mesh, instead of both importing it in turn)

    name = options.get("name") or os.path.basename(str(path_or_bytes))
    if isinstance(path_or_bytes, bytes | bytearray | memoryview):
        name = options.get("name") or "the upload"
    fields = run_isolated(
        _read_mesh,
        path_or_bytes,
        options,
        name=name,
        reader="model reader",
        progress=progress,
        start_method=start_method,
    )
    return _rebuild(fields)


@dataclasses.dataclass(frozen=True)
class _Job:
    """What the child runs and how its refusals are worded."""

    target: Callable
    args: tuple
    kwargs: dict
    name: str
    reader: str
    memory: float
    seconds: float
    env: dict
    result: str  # the file in memory the child's value is pickled to


def _kill(child) -> None:
    """SIGKILL the child if it still runs (it may end by itself between the look and the
    kill: that is no error)."""
    if child.is_alive():
        with contextlib.suppress(ProcessLookupError):
            os.kill(child.pid, signal.SIGKILL)


def _context():
    """Fork when this process runs one thread (cheap, nothing to import again); else a
    fork server with the readers imported (forking a threaded server is unsafe)."""
    if threading.active_count() == 1 and "fork" in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("fork")
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(PRELOAD)
    return context


def _memory_dir() -> str | None:
    """A folder in memory (Linux's /dev/shm) for the mesh's arrays, else the temporary one."""
    return "/dev/shm" if os.path.isdir("/dev/shm") and os.access("/dev/shm", os.W_OK) else None


def _collect(child, receive, job: _Job, progress):
    """The value the child sends, its progress passed on; InputError otherwise."""
    deadline = time.monotonic() + job.seconds
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            _kill(child)
            raise InputError(_over_time(job.name, job.seconds))
        if receive.poll(min(POLL_S, left)):
            try:
                kind, payload = receive.recv()
            except (EOFError, OSError):
                child.join(timeout=5)
                raise InputError(_died(job, child.exitcode)) from None
            if kind == "progress":
                if progress is not None:
                    progress(*payload)
                continue
            if kind == "error":
                raise _refusal(payload)
            with open(job.result, "rb") as stored:
                return pickle.load(stored)
        if not child.is_alive():
            child.join()
            if receive.poll(0):  # the result raced the exit
                continue
            raise InputError(_died(job, child.exitcode))


def _refusal(payload) -> InputError:
    """The child's refusal as it raised it: (its InputError class, its line), or a line."""
    cls, line = payload if isinstance(payload, tuple) else (InputError, payload)
    if isinstance(cls, type) and issubclass(cls, InputError):
        try:
            return cls(line)
        except TypeError:  # a subclass made another way: its line, as an InputError
            pass
    return InputError(line)


def _over_time(name: str, seconds: float) -> str:
    return (
        f"{name}: reading it took more than the limit of {seconds:g} s (seconds to read a "
        f"file; {limits.LOAD_SECONDS.env} changes it)"
    )


def _died(job: _Job, exitcode: int | None) -> str:
    """The line for a reader that ended without an answer: killed by a signal, or out of
    memory in a way Python could not report."""
    if exitcode is not None and exitcode < 0:
        try:
            what = signal.Signals(-exitcode).name
        except ValueError:
            what = f"signal {-exitcode}"
        return f"{job.name}: the {job.reader} crashed ({what}); the file cannot be read"
    return (
        f"{job.name}: the {job.reader} ended without an answer (exit status {exitcode}); it "
        f"may need more than the {job.memory / 1e9:g} GB memory limit "
        f"({limits.LOAD_MEMORY.env} changes it)"
    )


def _limit_settings() -> dict[str, str | None]:
    """The limits' environment variables as they are now: a fork server started earlier
    would otherwise hand its children the environment of its start."""
    return {limit.env: os.environ.get(limit.env) for limit in limits.ALL_LIMITS}


def _child(send, job: _Job) -> None:
    """In the child: cap memory and CPU time, run the job, store its value (or send the
    one line).

    The memory cap is on the address space, on top of what the child already maps (a fork
    of a server shares its parent's mappings)."""
    _quiet()
    for key, value in job.env.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value
    _lower(resource.RLIMIT_AS, int(_mapped_bytes() + job.memory))
    _lower(resource.RLIMIT_CPU, int(job.seconds) + 2)  # a backstop: the parent kills it sooner

    def report(*payload) -> None:
        send.send(("progress", payload))

    name = job.name
    try:
        kwargs = dict(job.kwargs)
        if "progress" in _parameters(job.target):
            kwargs["progress"] = report
        value = job.target(*job.args, **kwargs)
        with open(job.result, "wb") as out:  # in memory: a pipe would copy it three times more
            pickle.dump(value, out, protocol=5)
        send.send(("done", None))
    except InputError as error:  # its class too: a LimitError stays one
        send.send(("error", (type(error), str(error))))
    except MemoryError:
        send.send(
            (
                "error",
                f"{name}: reading it needs more than the memory limit of "
                f"{job.memory / 1e9:g} GB (memory to read a file; {limits.LOAD_MEMORY.env} "
                "changes it)",
            )
        )
    except RecursionError:
        send.send(("error", f"{name}: the file nests too deeply to be read"))
    except Exception as error:  # a reader's own exception: bad input, in one line
        text = " ".join(str(error).split())[:300]
        send.send(("error", f"{name}: cannot read this file ({type(error).__name__}: {text})"))
    finally:
        send.close()


def _lower(kind: int, cap: int) -> None:
    """Set a resource limit to ``cap``, never above what this process may already use (a
    limit set by whoever started us stays in force, whichever is lower)."""
    soft, hard = resource.getrlimit(kind)
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    resource.setrlimit(kind, (cap, hard))


def _quiet() -> None:
    """The child says what it has to say through the pipe: its stderr (a reader's log
    lines, Python's dump of a crash) goes nowhere, so the caller's one line is the only one."""
    import faulthandler

    faulthandler.disable()
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 2)
    os.close(devnull)


def _mapped_bytes() -> int:
    """This process's virtual size (VmSize), 0 where /proc does not tell."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("VmSize:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError):
        pass
    return 0


def _parameters(function) -> set[str]:
    import inspect

    return set(inspect.signature(function).parameters)


def _read_mesh(path_or_bytes, options: dict, progress=None) -> dict:
    """In the child: the LoadedMesh's fields, its mesh as "vertices" and "faces" arrays."""
    from chainfold.planner.files.meshes import load_mesh

    if progress is not None and "progress" in _parameters(load_mesh):
        options = dict(options, progress=progress)
    loaded = load_mesh(path_or_bytes, **options)
    fields = {f.name: getattr(loaded, f.name) for f in dataclasses.fields(loaded)}
    mesh = fields.pop("mesh")
    fields["vertices"] = np.asarray(mesh.vertices)
    fields["faces"] = np.asarray(mesh.faces)
    return fields


def _rebuild(fields: dict):
    """The LoadedMesh of ``_read_mesh``'s fields."""
    import trimesh

    from chainfold.planner.files.meshes import LoadedMesh

    fields = dict(fields)
    vertices, faces = fields.pop("vertices"), fields.pop("faces")
    mesh = trimesh.Trimesh(vertices, faces, process=False, validate=False)
    return LoadedMesh(mesh=mesh, **fields)
