"""Distributed builds on Dask `distributed` (docs/design.md §6): the images of a build made by worker processes.

A work unit is one image (a still's step or an animation frame).  A worker builds its Stage, renders,
denoises and encodes it with the serial build's own code (`executor.ImageMaker.make`, into a temporary
folder) and sends back the PNG (and EXR) bytes with its content key and timings.  Only the build process
writes files (atomically) and the manifest (`Builder.commit`, under its lock), so the cache keeps one
writer.  Freshness is decided before anything is sent: a build with nothing stale never starts or
contacts a cluster.

Workers must run the client's Mitsuba and Dr.Jit versions, variant and render code (their pixels would
not match the cache key otherwise): `DaskRunner` checks every worker when it connects and refuses the
build, naming the worker, when one differs; each task checks again (a worker that joins later).

A task that raises is reported for its image as the serial build reports it (the worker's traceback;
the later steps of that figure are skipped); a worker that dies mid-task is replaced and its task runs
elsewhere (Dask reschedules it, `retries` covers a worker refusing it); Ctrl-C cancels what is in flight
and leaves no partial file and no manifest entry.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import tempfile
import threading
import time
import traceback
from dataclasses import dataclass, field, replace
from pathlib import Path
from urllib.parse import urlparse

from pipeline.cache import RENDER_SOURCES, code_digest, files_digest, module_files
from pipeline.executor import ImageMaker, ImageOutcome, versions
from pipeline.figures import FigureSpec
from pipeline.files import atomic_write_bytes

#: A worker makes each image in a temporary folder named so (then its pid): one a killed worker left is findable.
WORKER_TMP_PREFIX = "vizquat-worker-"

#: Environment variable naming a running scheduler (`--scheduler` overrides it), as Dask itself reads it.
SCHEDULER_ENV = "DASK_SCHEDULER_ADDRESS"


class ClusterError(RuntimeError):
    """The cluster cannot build: it cannot be reached, or a worker would render other pixels than the client keys."""


class WorkerRefused(RuntimeError):
    """Raised in a task on a worker whose renderer or code differs from the client's (Dask retries it elsewhere)."""


# ---------------------------------------------------------------------------------------------
# what must match between the client and every worker


def expected_fingerprint(variant: str) -> dict:
    """What every worker must report: the client's Mitsuba/Dr.Jit versions, variant and render-code hash."""
    return {"versions": versions(), "variant": variant, "render_code": code_digest(RENDER_SOURCES)}


_worker_state: dict = {}


def worker_fingerprint() -> dict:
    """This process's renderer (selecting the variant, as a render would), for the client's check on connect.

    Returns
    -------
    dict
        'versions', 'variant' (or 'error' when no variant loads), 'render_code', and 'host', 'pid',
        'cpus', 'threads_env' (PIPELINE_THREADS as set for this worker, or None).
    """
    if "fingerprint" not in _worker_state:
        out = {"versions": versions(), "render_code": code_digest(RENDER_SOURCES), "host": _hostname(),
               "pid": os.getpid(), "cpus": os.cpu_count() or 1, "threads_env": os.environ.get("PIPELINE_THREADS")}
        try:
            from pipeline.render import select_variant

            out["variant"] = select_variant()
        except Exception as exc:  # a worker whose renderer cannot load is refused, not crashed
            out["variant"], out["error"] = None, f"{type(exc).__name__}: {exc}"
        _worker_state["fingerprint"] = out
    return dict(_worker_state["fingerprint"])


def mismatch(expect: dict, got: dict) -> str:
    """'' when a worker's fingerprint matches the client's, else what differs, in words."""
    if got.get("error"):
        return f"its renderer does not load ({got['error']})"
    diffs = []
    if got.get("versions") != expect["versions"]:
        diffs.append(f"it runs {got.get('versions')}, the client {expect['versions']}")
    if got.get("variant") != expect["variant"]:
        diffs.append(f"it renders with {got.get('variant')}, the client keys images with {expect['variant']}")
    if got.get("render_code") != expect["render_code"]:
        diffs.append("its render code (pipeline/render, palette.py, stage.py) differs from the client's checkout")
    return "; ".join(diffs)


def _hostname() -> str:
    import socket

    return socket.gethostname()


def _worker_address() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except ValueError:  # not on a worker (a direct call)
        return f"pid {os.getpid()}"


# ---------------------------------------------------------------------------------------------
# the task a worker runs


@dataclass(frozen=True)
class RemoteImage:
    """One image for a worker: the figure, which step or frame, the preset and the client's keying context."""

    spec: FigureSpec
    kind: str  # "step" or "frame"
    index: int
    preset: object
    common: tuple  # the client's (preset json, variant, versions): the worker keys with exactly these
    known_key: str | None  # the content key the client's cache holds with intact files
    modules_digest: str  # hash of the figure's module and every project module it imports, on the client
    expect: dict  # expected_fingerprint of the client
    threads: dict = field(default_factory=dict)  # worker host -> Dr.Jit threads


def _worker_spec(spec: FigureSpec, modules_digest: str) -> FigureSpec:
    """`spec` with this worker's copy of its scene file, refused unless its modules hash as on the client."""
    if not Path(spec.source_file).is_file():  # another machine: the same checkout, maybe elsewhere
        import importlib.util

        found = importlib.util.find_spec(spec.module)
        if found is None or not found.origin:
            raise WorkerRefused(f"worker {_worker_address()} cannot import {spec.module}: start `dask worker` "
                                "in the same checkout with PYTHONPATH set to it (README.md, 'Distributed builds')")
        spec = replace(spec, source_file=found.origin)
    if files_digest(module_files(spec.module, spec.source_file)) != modules_digest:
        raise WorkerRefused(f"worker {_worker_address()}: {spec.module} or a module it imports differs from the "
                            "client's (another checkout?); its pixels would not match the cache key")
    return spec


def _set_threads(threads: dict) -> None:
    """Dr.Jit threads of this worker: its host's cores shared by that host's worker processes."""
    n = threads.get(urlparse(_worker_address()).hostname)
    if n:
        import drjit as dr

        if dr.thread_count() != n:
            dr.set_thread_count(int(n))


def render_remote(job: RemoteImage) -> dict:
    """Make one image on a Dask worker and return its bytes: the task of a distributed build.

    Returns
    -------
    dict
        'made' (`executor.Made`, without files), 'data' (kind -> encoded bytes), 'worker' (address),
        'pack' (seconds reading the encoded files back), 'sent' (wall clock when done); or 'error'
        (the traceback, as the serial build reports it) and 'worker' when the scene or render failed.
    """
    worker = _worker_address()
    why = mismatch(job.expect, worker_fingerprint())
    if why:
        raise WorkerRefused(f"worker {worker} refused: {why}")
    _set_threads(job.threads)
    spec = _worker_spec(job.spec, job.modules_digest)
    try:
        with tempfile.TemporaryDirectory(prefix=f"{WORKER_TMP_PREFIX}{os.getpid()}-") as tmp:
            maker = ImageMaker(job.preset, Path(tmp), job.common[1], job.common)
            made = maker.make(spec, job.kind, job.index, job.known_key)
            t0 = time.perf_counter()
            data = {k: p.read_bytes() for k, p in made.files.items()}
            pack = time.perf_counter() - t0
    except Exception:
        return {"error": traceback.format_exc(), "worker": worker}
    if made.variant != job.common[1]:
        raise WorkerRefused(f"worker {worker} refused: it rendered with {made.variant}, not {job.common[1]}")
    made.files = {}
    return {"made": made, "data": data, "worker": worker, "pack": pack, "sent": time.time()}


# ---------------------------------------------------------------------------------------------
# the client


@dataclass
class _Unit:
    order: int
    spec: FigureSpec
    kind: str
    index: int
    skey: str
    fresh: bool
    future: object = None
    result: dict | None = None


@dataclass
class ClusterStats:
    """What the cluster cost a build: start-up, and per rendered image the overhead around the worker's work."""

    startup_s: float = 0.0
    workers: int = 0
    images: int = 0
    pack_s: float = 0.0  # reading the encoded files back on the worker
    transfer_s: float = 0.0  # worker done -> result on the client (serialisation, network, scheduler)
    store_s: float = 0.0  # writing the bytes and the manifest entry on the client
    where: dict = field(default_factory=dict)  # worker -> images rendered there

    def line(self) -> str:
        n = max(self.images, 1)
        per = ", ".join(f"{w} {k}" for w, k in sorted(self.where.items()))
        return (f"cluster: {self.workers} workers (connected in {self.startup_s:.1f}s); per image "
                f"pack {1000 * self.pack_s / n:.1f} ms, transfer {1000 * self.transfer_s / n:.1f} ms, "
                f"store {1000 * self.store_s / n:.1f} ms; rendered on: {per or 'none'}")


class DaskRunner:
    """Make a build's stale images on Dask workers: a `LocalCluster` of `workers` processes, or a running
    scheduler at `scheduler` ('tcp://host:port').  Connected lazily, on the first stale image.

    Parameters
    ----------
    workers : int, optional
        Start a LocalCluster of this many single-threaded worker processes; Dr.Jit in each gets
        cores / workers threads (PIPELINE_THREADS, when set, wins).
    scheduler : str, optional
        The address of a running scheduler (`dask scheduler`), instead of `workers`.
    retries : int
        How often a task a worker refused is tried again (a worker that dies is handled by Dask
        itself: its task is rescheduled, up to `distributed.scheduler.allowed-failures` deaths).
    timeout : float
        Seconds to wait for the scheduler and the first worker.

    Examples
    --------
    >>> with DaskRunner(workers=2) as runner:                      # doctest: +SKIP
    ...     build_figures(specs, get_preset("ci"), runner=runner)
    """

    def __init__(self, workers: int | None = None, scheduler: str | None = None, retries: int = 2,
                 timeout: float = 60.0):
        if (workers is None) == (scheduler is None):
            raise ValueError("DaskRunner takes workers=N or scheduler='tcp://host:port', exactly one of them")
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
            raise ValueError(f"workers must be a positive integer, got {workers!r}")
        if scheduler is not None and "://" not in scheduler:
            raise ValueError(f"scheduler must be an address like tcp://host:8786, got {scheduler!r}")
        self.workers, self.scheduler, self.retries, self.timeout = workers, scheduler, retries, timeout
        self.client = None
        self.cluster = None
        self.threads: dict = {}
        self.stats = ClusterStats()

    @property
    def where(self) -> str:
        return f"a LocalCluster of {self.workers} workers" if self.workers else f"the scheduler at {self.scheduler}"

    def __enter__(self) -> DaskRunner:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Disconnect, and stop the LocalCluster this runner started (a running scheduler is left running)."""
        client, cluster, self.client, self.cluster = self.client, self.cluster, None, None
        log = logging.getLogger("distributed")
        level = log.level
        log.setLevel(logging.CRITICAL)  # connections closing mid-heartbeat are expected here, not news
        try:
            with contextlib.suppress(Exception):
                if client is not None:
                    client.close(timeout=10)
            with contextlib.suppress(Exception):
                if cluster is not None:
                    cluster.close(timeout=10)
        finally:
            log.setLevel(level)

    def connect(self, variant: str):
        """Start or reach the cluster and check every worker against the client; the `distributed.Client`."""
        if self.client is not None:
            return self.client
        import distributed

        t0 = time.perf_counter()
        try:
            if self.workers:
                threads = os.environ.get("PIPELINE_THREADS") or str(max(1, (os.cpu_count() or 1) // self.workers))
                self.cluster = distributed.LocalCluster(
                    n_workers=self.workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                    silence_logs=logging.CRITICAL, env={"PIPELINE_THREADS": threads})  # failures: per image
                self.client = distributed.Client(self.cluster, timeout=self.timeout)
            else:
                self.client = distributed.Client(self.scheduler, timeout=self.timeout)
            self.client.wait_for_workers(1, timeout=self.timeout)
        except (OSError, TimeoutError) as exc:
            self.close()
            raise ClusterError(f"cannot reach {self.where}: {type(exc).__name__}: {exc}") from exc
        expect = expected_fingerprint(variant)
        prints = self.client.run(worker_fingerprint)
        bad = {w: mismatch(expect, f) for w, f in prints.items()}
        bad = {w: why for w, why in bad.items() if why}
        if bad:
            self.close()
            raise ClusterError("refusing the cluster: its pixels would not match the cache keys; "
                               + "; ".join(f"worker {w}: {why}" for w, why in sorted(bad.items())))
        per_host: dict[str, list] = {}
        for w, f in prints.items():
            per_host.setdefault(urlparse(w).hostname, []).append(f)
        self.threads = {host: max(1, fs[0]["cpus"] // len(fs)) for host, fs in per_host.items()
                        if not fs[0]["threads_env"]}
        self.stats.startup_s = time.perf_counter() - t0
        self.stats.workers = len(prints)
        return self.client

    def build(self, builder, specs: list[FigureSpec], skeys: dict, fkeys: dict, report) -> None:
        """The distributed counterpart of `Builder.build`'s loop: outcomes into `report`, files by `builder`."""
        units: list[_Unit] = []
        chains: dict[tuple[str, str], list[_Unit]] = {}
        for spec in specs:
            todo = [("frame", k, fkeys.get(spec.id)) for k in builder.frames_of(spec)] if spec.animated else []
            todo += [("step", k, skeys[spec.id]) for k in range(spec.steps if builder.preset.stills else 0)]
            for kind, index, skey in todo:
                u = _Unit(len(units), spec, kind, index, skey, builder.source_fresh(spec, kind, index, skey))
                units.append(u)
                chains.setdefault((spec.id, kind), []).append(u)
        order: dict[int, float] = {}  # id(outcome) -> place in the serial build's order
        state = {key: {"next": 0, "failed": False} for key in chains}

        def emit(o: ImageOutcome, place: float) -> None:
            order[id(o)] = place
            report.outcomes.append(o)
            builder.on_image(o)

        def advance(key) -> None:
            """Commit the chain's images in order, as far as they are done (a failure skips the rest)."""
            chain, st = chains[key], state[key]
            while st["next"] < len(chain):
                u = chain[st["next"]]
                if st["failed"]:
                    emit(builder.skipped(u.spec, u.kind, u.index), u.order)
                elif u.fresh:
                    emit(ImageOutcome(u.spec.id, u.index, "cached", kind=u.kind), u.order)
                elif u.result is None:
                    return
                else:
                    o = self._store(builder, u)
                    u.result = {}  # free the bytes
                    emit(o, u.order)
                    if o.status == "failed":
                        st["failed"] = True
                        self._cancel([v.future for v in chain[st["next"] + 1:] if v.future is not None])
                st["next"] += 1
            if key[1] == "frame" and not st["failed"] and not st.get("video"):
                st["video"] = True
                before = len(report.outcomes)
                builder.finish_animation(chain[0].spec, report)
                for o in report.outcomes[before:]:
                    order[id(o)] = chain[-1].order + 0.5

        stale = [u for u in units if not u.fresh]
        try:
            if stale:
                self._submit(builder, stale)
            for key in chains:
                advance(key)
            pending = {u.future: u for u in stale}
            last = 0.0
            while pending:
                import distributed

                try:
                    done, _ = distributed.wait(list(pending), timeout=0.5, return_when="FIRST_COMPLETED")
                except TimeoutError:  # nothing finished in this half second: refresh the progress line
                    done = []
                for f in done:
                    u = pending.pop(f)
                    u.result, u.future = self._result(f), None  # the worker may forget the bytes now
                    advance((u.spec.id, u.kind))
                for f in [f for f, u in pending.items() if state[(u.spec.id, u.kind)]["failed"]]:
                    u = pending.pop(f)  # cancelled: its chain already reported it as skipped
                if time.perf_counter() - last > 1.0 or not pending:
                    last = time.perf_counter()
                    builder.on_progress(self._progress(len(units), sum(s["next"] for s in state.values()),
                                                       len(pending)))
        except KeyboardInterrupt:
            self._cancel([u.future for u in stale if u.future is not None])
            raise
        report.outcomes.sort(key=lambda o: order.get(id(o), len(units)))

    def _submit(self, builder, stale: list[_Unit]) -> None:
        client = self.connect(builder.variant)
        expect = expected_fingerprint(builder.variant)
        digests: dict[str, str] = {}
        for u in stale:
            if u.spec.id not in digests:
                digests[u.spec.id] = files_digest(module_files(u.spec.module, u.spec.source_file))
            job = RemoteImage(u.spec, u.kind, u.index, builder.preset, builder._common,
                              builder.known_key(u.spec, u.kind, u.index), digests[u.spec.id], expect, self.threads)
            u.future = client.submit(render_remote, job, key=f"vizquat-{builder.image_id(u.spec, u.kind, u.index)}-"
                                     f"{os.getpid()}-{time.time_ns()}", pure=False, retries=self.retries,
                                     priority=-u.order)

    @staticmethod
    def _result(future) -> dict:
        try:
            return dict(future.result(), arrived=time.time())
        except Exception as exc:  # the worker died too often, refused it, or the scheduler went away
            return {"error": "".join(traceback.format_exception(exc)), "worker": ""}

    def _cancel(self, futures: list) -> None:
        if futures and self.client is not None:
            with contextlib.suppress(Exception):
                self.client.cancel(futures, force=True)

    def _store(self, builder, u: _Unit) -> ImageOutcome:
        """Write one worker result's files and manifest entry (Ctrl-C waits until both are done)."""
        r = u.result
        if "error" in r:
            return ImageOutcome(u.spec.id, u.index, "failed", error=r["error"], kind=u.kind, worker=r["worker"])
        t0 = time.perf_counter()
        transfer = max(0.0, r["arrived"] - r["sent"])
        made = r["made"]
        with _uninterrupted():
            try:
                if not made.cached:
                    made.files = builder.files_of(u.spec, u.kind, u.index)
                    for k, path in made.files.items():
                        atomic_write_bytes(path, r["data"][k])
                o = builder.commit(u.spec, u.kind, u.index, u.skey, made, worker=r["worker"])
            except Exception:
                return ImageOutcome(u.spec.id, u.index, "failed", error=traceback.format_exc(), kind=u.kind,
                                    worker=r["worker"])
        if o.status == "rendered":
            s = self.stats
            s.images += 1
            s.pack_s += r["pack"]
            s.transfer_s += transfer
            s.store_s += time.perf_counter() - t0
            s.where[r["worker"]] = s.where.get(r["worker"], 0) + 1
            o.timings = dict(o.timings, pack=r["pack"], transfer=transfer, store=time.perf_counter() - t0)
        return o

    def _progress(self, total: int, done: int, in_flight: int) -> str:
        """'12/48 done, 2 in flight; 127.0.0.1:41235 5 (1 running), ...' for the progress bar."""
        running: dict = {}
        with contextlib.suppress(Exception):
            running = {w: len(keys) for w, keys in self.client.processing().items()}
        workers = sorted(set(running) | set(self.stats.where))
        per = ", ".join(f"{_short(w)} {self.stats.where.get(w, 0)}" + (f" (+{running[w]})" if running.get(w) else "")
                        for w in workers)
        return f"{done}/{total} done, {in_flight} in flight; {per}"


def _short(address: str) -> str:
    """'127.0.0.1:41235' for 'tcp://127.0.0.1:41235'."""
    return address.split("://", 1)[-1]


@contextlib.contextmanager
def _uninterrupted():
    """Hold Ctrl-C (SIGINT) while an image's files and manifest entry are written; raise it right after."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught = []
    old = signal.signal(signal.SIGINT, lambda *a: caught.append(a))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
        if caught:
            raise KeyboardInterrupt
