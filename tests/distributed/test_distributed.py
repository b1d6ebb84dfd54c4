"""Distributed builds (pipeline/distributed.py): the same bytes as the serial build, one writer, faults handled.

A 2-worker LocalCluster is shared by the tests of this file (started on first use); the
`--scheduler` test starts `dask scheduler` and two `dask worker` processes on 127.0.0.1.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import psutil
import pytest

from pipeline.cache import Manifest
from pipeline.distributed import WORKER_TMP_PREFIX, ClusterError, DaskRunner
from pipeline.executor import Builder, build_figures, building_on, image_paths
from pipeline.figures import discover
from pipeline.presets import get_preset
from pipeline.render import planned_variant
from tests.support import ROOT, TINY, small_stage, spec

DASK = Path(sys.executable).with_name("dask")


@pytest.fixture(scope="module")
def runner():
    with DaskRunner(workers=2) as r:
        yield r


def outputs(root: Path) -> dict[str, bytes]:
    """Every PNG and EXR under `root`, by path relative to it."""
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.suffix in (".png", ".exr")}


def entries(root: Path, preset_key: str) -> dict:
    return json.loads((root / preset_key / "manifest.json").read_text())["images"]


def no_temp_files(root: Path) -> bool:
    return not [p for p in root.rglob("*") if ".tmp" in p.name]


def test_two_worker_cluster_builds_the_serial_bytes_and_the_same_cache(tmp_path, runner):
    specs = discover(lazy=True).select(["part1/frames_2d", "part1/half_angle"])
    ci = get_preset("ci")
    serial, cluster = tmp_path / "serial", tmp_path / "cluster"
    a = build_figures(specs, ci, root=serial, progress="quiet")
    b = build_figures(specs, ci, root=cluster, progress="quiet", runner=runner)
    assert a.ok and b.ok and a.count("rendered") == b.count("rendered") == 4
    assert outputs(serial) == outputs(cluster) and len(outputs(serial)) == 8  # PNG + EXR of 4 images
    workers = {o.worker for o in b.outcomes}
    assert all(w.startswith("tcp://127.0.0.1:") for w in workers)
    ea, eb = entries(serial, "ci"), entries(cluster, "ci")
    assert set(ea) == set(eb)
    for image_id in ea:  # the same keys: a cluster build fills the local build's cache
        assert (ea[image_id]["key"], ea[image_id]["source_key"], ea[image_id]["checks"]) == \
            (eb[image_id]["key"], eb[image_id]["source_key"], eb[image_id]["checks"])
        assert eb[image_id]["rendered_on"] in workers
    again = build_figures(specs, ci, root=cluster, progress="quiet")  # serial, over the cluster's output
    assert again.count("cached") == 4 and again.count("rendered") == 0


def test_a_failing_scene_is_reported_per_image_as_in_the_serial_build(tmp_path, runner):
    def breaks_at_step_two(step=0):
        if step == 1:
            raise RuntimeError("scene exploded at step two")
        return small_stage(x=0.1 * step)

    s = spec(tmp_path, "breaks", breaks_at_step_two, steps=3)
    ok = spec(tmp_path, "fine", small_stage)
    a = Builder(TINY, root=tmp_path / "serial").build([s, ok])
    lines = []
    b = Builder(TINY, root=tmp_path / "cluster", runner=runner, on_progress=lines.append).build([s, ok])
    assert [(o.fig_id, o.step, o.status) for o in a.outcomes] == [(o.fig_id, o.step, o.status) for o in b.outcomes]
    assert [o.status for o in b.outcomes] == ["rendered", "failed", "failed", "rendered"]
    assert "RuntimeError: scene exploded at step two" in b.outcomes[1].error  # the worker's traceback
    assert b.outcomes[2].error == a.outcomes[2].error == "skipped after an earlier step failed"
    assert b.failed_figures == a.failed_figures == ["part9/breaks"]
    assert outputs(tmp_path / "serial") == outputs(tmp_path / "cluster")
    # the progress line: images done / in flight / per worker
    assert re.fullmatch(r"4/4 done, 0 in flight; (127\.0\.0\.1:\d+ \d+( \(\+\d+\))?(, )?)+", lines[-1]), lines[-1]


def test_a_worker_killed_mid_task_is_replaced_and_the_build_completes(tmp_path, runner):
    marker = tmp_path / "killed.pid"

    def dies_once(step=0):
        if step == 1 and not marker.exists():  # the first attempt kills its own worker process
            marker.write_text(str(os.getpid()))
            os.kill(os.getpid(), signal.SIGKILL)
        return small_stage(x=0.3 * step, label=f"s{step}")

    s = spec(tmp_path, "dies_once", dies_once, steps=2)
    marker.write_text("serial")  # the serial reference build must not kill pytest
    Builder(TINY, root=tmp_path / "serial").build([s])
    marker.unlink()
    report = Builder(TINY, root=tmp_path / "cluster", runner=runner).build([s])
    killed = int(marker.read_text())
    assert killed != os.getpid()
    assert not psutil.pid_exists(killed) or psutil.Process(killed).status() == psutil.STATUS_ZOMBIE  # it died
    for left in Path(tempfile.gettempdir()).glob(f"{WORKER_TMP_PREFIX}{killed}-*"):  # the dead worker's folder
        shutil.rmtree(left)
    assert [o.status for o in report.outcomes] == ["rendered"] * 2, [o.error for o in report.outcomes]
    assert outputs(tmp_path / "serial") == outputs(tmp_path / "cluster")
    assert Manifest(tmp_path / "cluster" / TINY.key / "manifest.json").damaged(Manifest.image_id(s.id, 1)) == []


def test_ctrl_c_cancels_what_is_in_flight_and_leaves_no_partial_output(tmp_path, runner):
    def slow(step=0):
        time.sleep(1.5)
        return small_stage(x=0.1 * step)

    s = spec(tmp_path, "slow", slow, steps=6)
    out = tmp_path / "figures"
    seen = []

    def interrupt_after_first(o):
        seen.append(o)
        os.kill(os.getpid(), signal.SIGINT)  # as Ctrl-C in the terminal

    # Ctrl-C as a terminal delivers it: Python's own handler (an earlier test in the same process, or a
    # library it loaded, may have left another one installed)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            Builder(TINY, root=out, runner=runner, on_image=interrupt_after_first).build([s])
    finally:
        signal.signal(signal.SIGINT, previous)
    assert len(seen) == 1 and seen[0].status == "rendered"
    deadline = time.monotonic() + 20
    while any(runner.client.processing().values()) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not any(runner.client.processing().values())  # nothing left running on the workers
    assert no_temp_files(out)
    manifest = Manifest(out / TINY.key / "manifest.json")
    recorded = set(manifest.entries)
    assert recorded and recorded < {Manifest.image_id(s.id, k) for k in range(6)}
    assert all(manifest.damaged(i) == [] for i in recorded)
    written = {p for p in (out / TINY.key).rglob("*") if p.suffix in (".png", ".exr")}
    assert written == {p for i in recorded for p in image_paths(TINY.key, s.id, int(i.split("#")[1]) - 1, out).values()}


def test_a_no_op_build_never_contacts_the_cluster(tmp_path):
    s = spec(tmp_path, "noop", small_stage)
    out = tmp_path / "figures"
    Builder(TINY, root=out).build([s])
    nowhere = DaskRunner(scheduler="tcp://127.0.0.1:9", timeout=2)  # nothing listens there
    again = Builder(TINY, root=out, runner=nowhere).build([s])
    assert again.count("cached") == 1 and nowhere.client is None
    with building_on(nowhere):  # how the deck's build_figures calls get the CLI's runner
        assert build_figures([s], TINY, root=out, progress="quiet").count("cached") == 1
    assert nowhere.client is None
    Path(s.source_file).write_text("# edited: now stale\n")
    with pytest.raises(ClusterError, match="cannot reach the scheduler at tcp://127.0.0.1:9"):
        with building_on(nowhere):
            build_figures([s], TINY, root=out, progress="quiet")
    assert no_temp_files(out)


def test_a_worker_with_another_variant_is_refused(tmp_path):
    import distributed

    other = "scalar_rgb" if planned_variant() == "llvm_ad_rgb" else "llvm_ad_rgb"
    s = spec(tmp_path, "refused", small_stage)
    out = tmp_path / "figures"
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=":0",
                                  env={"PIPELINE_VARIANT": other}) as cluster:
        with DaskRunner(scheduler=cluster.scheduler_address) as r:
            with pytest.raises(ClusterError, match="refusing the cluster") as err:
                Builder(TINY, root=out, runner=r).build([s])
    assert other in str(err.value) or "does not load" in str(err.value)
    assert not image_paths(TINY.key, s.id, 0, out)["png"].exists()
    assert s.id + "#1" not in Manifest(out / TINY.key / "manifest.json").entries


def _free_scheduler(tmp_path, env):
    """`dask scheduler` + two `dask worker` processes on 127.0.0.1; (address, processes)."""
    sfile = tmp_path / "scheduler.json"
    log = open(tmp_path / "dask.log", "w")
    procs = [subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                               "--scheduler-file", str(sfile)], cwd=ROOT, env=env, stdout=log, stderr=log)]
    deadline, address = time.monotonic() + 180, None
    while address is None and time.monotonic() < deadline and procs[0].poll() is None:
        try:
            address = json.loads(sfile.read_text())["address"]
        except (OSError, ValueError, KeyError):  # not written yet, or half written
            time.sleep(0.2)
    if address is None:
        procs[0].kill()
        pytest.fail("dask scheduler did not start:\n" + (tmp_path / "dask.log").read_text())
    for k in range(2):
        procs.append(subprocess.Popen([str(DASK), "worker", address, "--host", "127.0.0.1", "--nthreads", "1",
                                       "--no-dashboard", "--no-nanny", "--name", f"w{k}"],
                                      cwd=ROOT, env=env, stdout=log, stderr=log))
    return address, procs


def test_build_through_a_running_scheduler_with_two_worker_processes(tmp_path):
    import distributed

    env = dict(os.environ, PYTHONPATH=str(ROOT), PIPELINE_THREADS="1")
    env.pop("PIPELINE_FIGURES_DIR", None)
    address, procs = _free_scheduler(tmp_path, env)
    try:
        with distributed.Client(address, timeout=60) as c:
            c.wait_for_workers(2, timeout=120)
            workers = set(c.scheduler_info()["workers"])
        preset = get_preset("ci").override(width=96, height=54, spp=4)
        r = subprocess.run([sys.executable, "-m", "pipeline", "build", "part1/sign_continuity", "-q", "ci",
                            "--width", "96", "--height", "54", "--spp", "4", "--no-progress", "--scheduler", address],
                           cwd=ROOT, env=dict(env, PIPELINE_FIGURES_DIR=str(tmp_path / "cluster")),
                           capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr
        assert "2 rendered" in r.stderr and "cluster: 2 workers" in r.stderr
        specs = discover(lazy=True).select(["part1/sign_continuity"])
        assert build_figures(specs, preset, root=tmp_path / "serial", progress="quiet").ok
        assert outputs(tmp_path / "serial") == outputs(tmp_path / "cluster") and outputs(tmp_path / "serial")
        assert {e["rendered_on"] for e in entries(tmp_path / "cluster", preset.key).values()} <= workers
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()


def test_the_scheduler_address_comes_from_the_flag_or_the_environment(monkeypatch):
    from pipeline.cli import _parser, _runner

    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS", raising=False)
    assert _runner(_parser().parse_args(["build"])) is None  # the serial build stays the default
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "tcp://10.1.2.3:8786")
    assert _runner(_parser().parse_args(["build"])).scheduler == "tcp://10.1.2.3:8786"
    assert _runner(_parser().parse_args(["deck", "--scheduler", "tcp://h:1"])).scheduler == "tcp://h:1"
    assert _runner(_parser().parse_args(["build", "--workers", "3"])).workers == 3  # --workers wins


def test_cluster_options_are_checked():
    def run(*args):
        return subprocess.run([sys.executable, "-m", "pipeline", "build", "part1/half_angle", "-q", "ci", *args],
                              cwd=ROOT, capture_output=True, text=True, timeout=120)

    r = run("--workers", "0")
    assert r.returncode == 2 and "--workers takes a positive number" in r.stderr
    r = run("--workers", "2", "--scheduler", "tcp://127.0.0.1:8786")
    assert r.returncode == 2 and "not allowed with argument" in r.stderr
    r = run("--scheduler", "127.0.0.1:8786")
    assert r.returncode == 2 and "tcp://host:8786" in r.stderr
    with pytest.raises(ValueError, match="exactly one"):
        DaskRunner()
