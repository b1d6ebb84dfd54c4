"""Variant choice: the libLLVM probe survives crashing libraries, caches, and falls back cleanly."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from pipeline.render import variant

LLVM15 = "/usr/lib/x86_64-linux-gnu/libLLVM-15.so.1"
ROOT = Path(__file__).resolve().parents[2]


def test_version_parsing_and_search_order(tmp_path):
    for name in ("libLLVM.so.19.1", "libLLVM-17.so", "libLLVM-15.so.1", "libLLVMX86CodeGen.a", "libLLVMCore.so"):
        (tmp_path / name).write_bytes(b"x")
    os.symlink(tmp_path / "libLLVM.so.19.1", tmp_path / "libLLVM-19.so")
    found = variant.find_libllvm([str(tmp_path)])
    assert [v for v, _ in found] == [19, 17, 15]  # newest first, one entry per real file, no static/component libs
    assert found[0][1].endswith("libLLVM.so.19.1")
    assert variant.llvm_version("/x/libLLVM-14.0.6.so.1") == 14


@pytest.mark.skipif(not os.path.exists(LLVM15), reason="needs Debian's libllvm15")
def test_probe_rejects_llvm15_without_killing_us():
    res = variant.probe_llvm(LLVM15)  # aborts (SIGABRT) in the subprocess
    assert res.usable is False
    assert "signal" in res.detail or "exit status" in res.detail
    assert res.version == 15


def test_probe_accepts_the_library_in_use(pr):
    info = pr.variant_info()
    if info["variant"] != "llvm_ad_rgb":
        pytest.skip("no working libLLVM on this machine")
    res = variant.probe_llvm(info["libllvm"])
    assert res.usable, res.detail


def test_resolve_skips_old_versions_unprobed_and_caches(tmp_path, monkeypatch):
    libs = tmp_path / "lib"
    libs.mkdir()
    (libs / "libLLVM.so.20.1").write_bytes(b"not a library")
    if os.path.exists(LLVM15):
        os.symlink(LLVM15, libs / "libLLVM-15.so.1")
    probed = []
    real_probe = variant.probe_llvm

    def spy(path, timeout=variant.PROBE_TIMEOUT):
        probed.append(os.path.basename(path))
        return real_probe(path, timeout)

    monkeypatch.setattr(variant, "probe_llvm", spy)
    env = {k: v for k, v in os.environ.items() if k != "DRJIT_LIBLLVM_PATH"}
    info = variant.resolve_libllvm([str(libs)], tmp_path / "cache", environ=env)
    assert info["path"] is None
    assert probed == ["libLLVM.so.20.1"]  # 15 is < 17: never probed
    assert "not probed" in info["reason"] or not os.path.exists(LLVM15)
    data = json.loads((tmp_path / "cache" / "variant.json").read_text())
    (key, entry), = data["probes"].items()
    assert "libLLVM.so.20.1" in key and "mitsuba=" in key and "drjit=" in key and entry["usable"] is False
    # second call: answered from the cache, no subprocess
    probed.clear()
    variant.resolve_libllvm([str(libs)], tmp_path / "cache", environ=env)
    assert probed == []
    # the cache key follows the file: touching it re-probes
    os.utime(libs / "libLLVM.so.20.1", ns=(1, 1))
    variant.resolve_libllvm([str(libs)], tmp_path / "cache", environ=env)
    assert probed == ["libLLVM.so.20.1"]


def test_falls_back_to_scalar_with_one_warning(tmp_path):
    libs = tmp_path / "lib"
    libs.mkdir()
    (libs / "libLLVM.so.21.1").write_bytes(b"garbage")
    if os.path.exists(LLVM15):
        os.symlink(LLVM15, libs / "libLLVM-15.so.1")
    code = (
        "import warnings\n"
        "warnings.simplefilter('always')\n"
        "with warnings.catch_warnings(record=True) as w:\n"
        "    import pipeline.render as pr\n"
        "    v = pr.select_variant()\n"
        "    pr.select_variant()\n"
        "    from render_helpers import tube_scene\n"
        "    from pipeline.presets import get_preset\n"
        "    res = pr.render_stage(tube_scene(), get_preset('ci').override(width=32, height=18, spp=1, aov_spp=1))\n"
        "print('VARIANT', v, res.color.shape, pr.variant_info()['libllvm'])\n"
        "print('WARNINGS', sum('scalar_rgb' in str(x.message) for x in w))\n"
        "print('MSG', [str(x.message) for x in w if 'scalar_rgb' in str(x.message)][0])\n"
        "from pipeline.render import variant\n"
        "print('LOADED', variant._loaded_libllvm())\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("DRJIT_LIBLLVM_PATH", "PIPELINE_VARIANT")}
    env.update(PIPELINE_LLVM_SEARCH_PATH=str(libs), PIPELINE_CACHE_DIR=str(tmp_path / "cache"),
               PYTHONPATH=os.pathsep.join([str(ROOT), str(Path(__file__).parent)]))
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = proc.stdout
    assert "VARIANT scalar_rgb (18, 32, 3) None" in out
    assert "WARNINGS 1" in out
    assert "apt-get install libllvm19" in out
    # Dr.Jit was kept off the system libLLVMs (it would load one by itself otherwise)
    assert "LOADED []" in out


def test_forced_variants(pr, monkeypatch):
    with pytest.raises(variant.VariantError, match="unknown render variant"):
        variant.select_variant("cuda_ad_rgb")
    monkeypatch.setenv("PIPELINE_VARIANT", "nonsense")
    with pytest.raises(variant.VariantError):
        variant.select_variant()


def test_variant_info_fields(pr):
    info = pr.variant_info()
    assert info["variant"] in ("llvm_ad_rgb", "scalar_rgb")
    assert info["mitsuba"] == "3.9.1" and info["drjit"] == "1.5.0"
    assert info["threads"] >= 1
    if info["variant"] == "llvm_ad_rgb":
        assert os.path.exists(info["libllvm"]) and info["libllvm_version"] >= 17
