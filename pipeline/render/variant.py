"""Choose the Mitsuba variant, and the libLLVM behind `llvm_ad_rgb`, safely (docs/design.md §5).

Dr.Jit 1.5 loads libLLVM when `drjit` is *imported*, from `DRJIT_LIBLLVM_PATH` if set (no
fallback if that file fails) or else the last `libLLVM*.so*` in the system folders.  LLVM 14 is
refused cleanly, but LLVM 15 and 16 abort the whole process (SIGABRT, "LLVM ERROR: Cannot select
... fminimum") at the first kernel compile.  So:

1. `prepare_environment()` runs *before* mitsuba/drjit are imported (the package `__init__`
   calls it first): it picks a libLLVM, proven by a tiny render in a **subprocess**, and sets
   `DRJIT_LIBLLVM_PATH`.  Probe results are cached on disk (`<cache>/variant.json`) keyed by the
   library's real path, size and mtime and the mitsuba/drjit versions, so a build pays the
   probe (a few seconds) once.  If no library works, `DRJIT_LIBLLVM_PATH` is pointed at a path
   that cannot load, so Dr.Jit never picks a crashing system LLVM by itself.
2. `select_variant()` calls `mi.set_variant` (`llvm_ad_rgb` when a proven libLLVM is the one
   loaded in this process, else `scalar_rgb` with ONE warning saying what to install) and fixes
   Dr.Jit's thread count (`PIPELINE_THREADS`, default: all cores) for determinism.

Environment: `PIPELINE_VARIANT` (scalar_rgb | llvm_ad_rgb) forces a variant;
`DRJIT_LIBLLVM_PATH` names the library to use (probed too; not searched further if it fails);
`PIPELINE_LLVM_SEARCH_PATH` (os.pathsep-separated folders) replaces the default search folders;
`PIPELINE_CACHE_DIR` is the cache folder (default `<repo>/.cache`); `PIPELINE_THREADS`.

This module must not import mitsuba or drjit at module level.
"""

from __future__ import annotations

import glob
import json
import os
import re
import subprocess
import sys
import tempfile
import warnings
from dataclasses import asdict, dataclass
from importlib import metadata
from pathlib import Path

from pipeline.config import paths
from pipeline.files import atomic_write_text

VARIANTS = ("llvm_ad_rgb", "scalar_rgb")
MIN_LLVM = 17  # Dr.Jit 1.5 needs LLVM >= 17 in practice (15/16 abort, 14 is refused).
PROBE_TIMEOUT = 180.0  # seconds; first kernel compile of the probe takes a few seconds
PROBE_SCHEMA = 1
DEFAULT_SEARCH_DIRS = ("/usr/lib/x86_64-linux-gnu", "/usr/lib/llvm-*/lib", "/usr/local/lib")
INSTALL_HINT = (
    "install LLVM >= 17 (Debian 12: `apt-get install libllvm19`; Ubuntu: `apt-get install "
    "libllvm18`) or point DRJIT_LIBLLVM_PATH at a libLLVM.so of version >= 17"
)
_DISABLED_NAME = "no-usable-libLLVM.so"  # a path that cannot load: keeps Dr.Jit off bad LLVMs

_LIB_RE = re.compile(r"^libLLVM(?:-(\d+)(?:[.\d]*))?\.so(?:\.(\d+)[.\d]*)?$")

_state: dict = {}  # process-wide: what prepare_environment / select_variant decided


class VariantError(RuntimeError):
    """A forced variant cannot be used."""


@dataclass(frozen=True)
class ProbeResult:
    path: str
    usable: bool
    detail: str
    version: int | None = None


# --------------------------------------------------------------------------- search


def cache_dir(explicit: str | os.PathLike | None = None) -> Path:
    if explicit is not None:
        return Path(explicit)
    return paths().cache


def llvm_version(path: str | os.PathLike) -> int | None:
    """Major LLVM version from a library's file name (following symlinks if the name has none)."""
    p = Path(path)
    for name in (p.name, Path(os.path.realpath(p)).name):
        m = _LIB_RE.match(name)
        if m and (m.group(1) or m.group(2)):
            return int(m.group(1) or m.group(2))
    return None


def find_libllvm(search_dirs=None) -> list[tuple[int, str]]:
    """(version, path) of the shared libLLVMs in the search folders, newest first, one per file."""
    if search_dirs is None:
        env = os.environ.get("PIPELINE_LLVM_SEARCH_PATH")
        search_dirs = env.split(os.pathsep) if env else DEFAULT_SEARCH_DIRS
    seen: dict[str, tuple[int, str]] = {}
    for pattern in search_dirs:
        for folder in sorted(glob.glob(str(pattern))):
            for path in sorted(glob.glob(os.path.join(folder, "libLLVM*.so*"))):
                if not _LIB_RE.match(os.path.basename(path)) or not os.path.isfile(path):
                    continue
                version = llvm_version(path)
                if version is None:
                    continue
                real = os.path.realpath(path)
                # Prefer the plain file over its symlinks, for readable messages.
                if real not in seen or path == real:
                    seen[real] = (version, path)
    return sorted(seen.values(), key=lambda vp: (-vp[0], vp[1]))


# --------------------------------------------------------------------------- probe

_PROBE_CODE = r"""
import sys
import numpy as np
import drjit as dr
import mitsuba as mi
mi.set_variant("llvm_ad_rgb")
T = mi.ScalarTransform4f
scene = mi.load_dict({
    "type": "scene",
    "integrator": {"type": "path", "max_depth": 8},
    "sensor": {"type": "perspective", "fov": 40, "fov_axis": "x",
               "to_world": T().look_at(origin=[0, -4, 1], target=[0, 0, 0], up=[0, 0, 1]),
               "film": {"type": "hdrfilm", "width": 24, "height": 16, "rfilter": {"type": "box"}},
               "sampler": {"type": "multijitter", "sample_count": 4}},
    "env": {"type": "constant", "radiance": {"type": "rgb", "value": 0.5}},
    "key": {"type": "rectangle", "to_world": T().look_at(origin=[-2, -2, 3], target=[0, 0, 0], up=[0, 0, 1]),
            "emitter": {"type": "area", "radiance": {"type": "rgb", "value": 4.0}}},
    "a": {"type": "sphere", "center": [-0.6, 0, 0], "radius": 0.5, "bsdf": {"type": "dielectric"}},
    "b": {"type": "sphere", "center": [0.6, 0, 0], "radius": 0.5,
          "bsdf": {"type": "mask", "opacity": 0.3, "bsdf": {"type": "roughplastic"}}},
    "c": {"type": "cube", "to_world": T().translate([0, 0, -1.5]), "bsdf": {"type": "diffuse"}},
})
img = np.array(mi.render(scene, spp=4))
assert img.shape == (16, 24, 3) and np.all(np.isfinite(img)) and img.mean() > 0.01, img.mean()
loaded = sorted({l.split()[-1] for l in open("/proc/self/maps") if "libLLVM" in l})
print("PROBE-OK", dr.__version__, mi.__version__, ";".join(loaded))
"""


def _versions() -> tuple[str, str]:
    def v(name):
        try:
            return metadata.version(name)
        except metadata.PackageNotFoundError:
            return "missing"

    return v("mitsuba"), v("drjit")


def _probe_key(path: str) -> str:
    real = os.path.realpath(path)
    st = os.stat(real)
    mi_v, dr_v = _versions()
    return f"{real}|{st.st_size}|{st.st_mtime_ns}|mitsuba={mi_v}|drjit={dr_v}|schema={PROBE_SCHEMA}"


def _load_cache(cdir: Path) -> dict:
    try:
        with open(cdir / "variant.json") as f:
            data = json.load(f)
        return data if isinstance(data, dict) and isinstance(data.get("probes"), dict) else {"probes": {}}
    except (OSError, ValueError):
        return {"probes": {}}


def _store_cache(cdir: Path, data: dict) -> None:
    try:
        cdir.mkdir(parents=True, exist_ok=True)
        atomic_write_text(cdir / "variant.json", json.dumps(data, indent=1, sort_keys=True))
    except OSError as exc:  # a read-only checkout must not break rendering
        warnings.warn(f"could not write the variant probe cache in {cdir}: {exc}", stacklevel=3)


def probe_llvm(path: str | os.PathLike, timeout: float = PROBE_TIMEOUT) -> ProbeResult:
    """Render a tiny `llvm_ad_rgb` scene in a subprocess using this libLLVM.

    Any crash, abort, nonzero exit, missing OK line or timeout means unusable.  Never raises
    for a bad library, and never touches the calling process's Dr.Jit.
    """
    path = str(path)
    version = llvm_version(path)
    if not os.path.isfile(path):
        return ProbeResult(path, False, "file not found", version)
    env = dict(os.environ)
    env["DRJIT_LIBLLVM_PATH"] = path
    env.pop("PIPELINE_VARIANT", None)
    try:
        # A private kernel cache: kernels compiled earlier by another libLLVM must not let a
        # broken one pass without compiling anything.
        with tempfile.TemporaryDirectory(prefix="drjit-probe-") as kernel_cache:
            env["DRJIT_CACHE_DIR"] = kernel_cache
            proc = subprocess.run(
                [sys.executable, "-c", _PROBE_CODE],
                env=env,
                capture_output=True,
                text=True,
                timeout=timeout,
            )
    except subprocess.TimeoutExpired:
        return ProbeResult(path, False, f"probe timed out after {timeout:.0f} s", version)
    except OSError as exc:
        return ProbeResult(path, False, f"probe could not start: {exc}", version)
    out = proc.stdout.strip().splitlines()
    ok_line = next((line for line in out if line.startswith("PROBE-OK")), None)
    if proc.returncode == 0 and ok_line is not None:
        loaded = ok_line.split()[-1] if len(ok_line.split()) > 3 else ""
        if loaded and os.path.realpath(path) not in loaded.split(";"):
            return ProbeResult(path, False, f"probe loaded a different libLLVM ({loaded})", version)
        return ProbeResult(path, True, "ok", version)
    if proc.returncode < 0:
        how = f"killed by signal {-proc.returncode}"
    else:
        how = f"exit status {proc.returncode}"
    tail = " | ".join(line for line in (proc.stderr.strip().splitlines() or [""])[:3])
    return ProbeResult(path, False, f"probe failed ({how}): {tail[:300]}", version)


def probe_cached(path: str, cdir: Path, *, refresh: bool = False) -> ProbeResult:
    """`probe_llvm` with the on-disk cache."""
    try:
        key = _probe_key(path)
    except OSError:
        return ProbeResult(path, False, "file not found", llvm_version(path))
    data = _load_cache(cdir)
    hit = data["probes"].get(key)
    if hit is not None and not refresh:
        return ProbeResult(**hit)
    result = probe_llvm(path)
    data = _load_cache(cdir)  # re-read: another process may have written meanwhile
    data["probes"][key] = asdict(result)
    _store_cache(cdir, data)
    return result


# --------------------------------------------------------------------------- decision


def _requested(force: str | None) -> str | None:
    req = force or os.environ.get("PIPELINE_VARIANT") or None
    if req is not None and req not in VARIANTS:
        raise VariantError(f"unknown render variant {req!r}; expected one of {VARIANTS}")
    return req


def resolve_libllvm(search_dirs=None, cdir=None, environ=None) -> dict:
    """Pick a working libLLVM without importing drjit.  Returns {'path', 'version', 'reason', 'tried'}.

    An explicit DRJIT_LIBLLVM_PATH (from `environ`, default os.environ) is probed alone; else
    the search folders are scanned newest first, skipping versions < MIN_LLVM unprobed.
    """
    environ = os.environ if environ is None else environ
    cdir = cache_dir(cdir)
    tried: list[str] = []
    explicit = environ.get("DRJIT_LIBLLVM_PATH")
    if explicit and os.path.basename(explicit) != _DISABLED_NAME:
        res = probe_cached(explicit, cdir)
        if res.usable:
            return {"path": explicit, "version": res.version, "reason": "DRJIT_LIBLLVM_PATH", "tried": [explicit]}
        return {
            "path": None,
            "version": None,
            "reason": f"DRJIT_LIBLLVM_PATH={explicit} is unusable: {res.detail}",
            "tried": [explicit],
        }
    candidates = find_libllvm(search_dirs)
    skipped = [f"{p} (LLVM {v} < {MIN_LLVM}, not probed)" for v, p in candidates if v < MIN_LLVM]
    for version, path in candidates:
        if version < MIN_LLVM:
            continue
        res = probe_cached(path, cdir)
        tried.append(f"{path}: {res.detail}")
        if res.usable:
            return {"path": path, "version": version, "reason": "searched", "tried": tried + skipped}
    found = "; ".join(tried + skipped) or "no libLLVM*.so* found"
    return {"path": None, "version": None, "reason": f"no working libLLVM ({found})", "tried": tried + skipped}


def prepare_environment(force: str | None = None, *, search_dirs=None, cdir=None) -> dict:
    """Decide the libLLVM and set DRJIT_LIBLLVM_PATH; call before importing mitsuba/drjit.

    Idempotent per process; a no-op for the LLVM part when scalar_rgb is requested.
    """
    if "llvm" in _state:
        return _state["llvm"]
    req = _requested(force)
    if req == "scalar_rgb":
        info = {"path": None, "version": None, "reason": "scalar_rgb requested", "tried": []}
    elif "drjit" in sys.modules:
        info = {"path": None, "version": None, "reason": "drjit imported before prepare_environment", "tried": []}
    else:
        info = resolve_libllvm(search_dirs, cdir)
        if info["path"] is not None:
            os.environ["DRJIT_LIBLLVM_PATH"] = info["path"]
        else:
            # Keep Dr.Jit from loading a crashing system LLVM by itself.
            os.environ["DRJIT_LIBLLVM_PATH"] = str(cache_dir(cdir) / _DISABLED_NAME)
    _state["llvm"] = info
    return info


def _loaded_libllvm() -> list[str]:
    try:
        with open("/proc/self/maps") as f:
            return sorted({line.split()[-1] for line in f if "libLLVM" in line and "/" in line})
    except OSError:
        return []


def planned_variant(force: str | None = None) -> str:
    """The variant `select_variant` will choose, without importing mitsuba or drjit (cheap: the
    libLLVM probe is cached).  Cache keys use it so a no-op build never loads the renderer."""
    if _state.get("variant"):
        return _state["variant"]
    req = _requested(force)
    if req == "scalar_rgb":
        return req
    llvm = prepare_environment(req)
    return "llvm_ad_rgb" if llvm.get("path") is not None else "scalar_rgb"


def select_variant(force: str | None = None, *, search_dirs=None, cdir=None) -> str:
    """Set and return the Mitsuba variant: llvm_ad_rgb if a proven libLLVM is loaded, else scalar_rgb.

    force / PIPELINE_VARIANT: "scalar_rgb" or "llvm_ad_rgb" (the latter raises VariantError
    when no working libLLVM exists).  Cheap after the first call.
    """
    req = _requested(force)
    if _state.get("variant") and (req is None or req == _state["variant"]):
        return _state["variant"]
    llvm = prepare_environment(req, search_dirs=search_dirs, cdir=cdir)
    import drjit as dr
    import mitsuba as mi

    variant, warning = "scalar_rgb", None
    if req != "scalar_rgb":
        loaded = _loaded_libllvm()
        path = llvm.get("path")
        if path is not None and (not loaded or os.path.realpath(path) in loaded):
            variant = "llvm_ad_rgb"
        elif path is None and loaded and llvm["reason"].startswith("drjit imported"):
            # drjit was imported early and chose a library itself: accept it only if proven.
            res = probe_cached(loaded[0], cache_dir(cdir))
            if res.usable:
                variant, llvm = "llvm_ad_rgb", {**llvm, "path": loaded[0], "version": res.version}
            else:
                llvm = {**llvm, "reason": f"{llvm['reason']}; it loaded {loaded[0]}: {res.detail}"}
        if variant == "scalar_rgb":
            if req == "llvm_ad_rgb":
                raise VariantError(f"llvm_ad_rgb was requested but is unusable: {llvm['reason']}; {INSTALL_HINT}")
            warning = (
                f"Mitsuba falls back to scalar_rgb (about 1.7x slower, different noise): "
                f"{llvm['reason']}. To render with llvm_ad_rgb, {INSTALL_HINT}."
            )
    mi.set_variant(variant)
    threads = int(os.environ.get("PIPELINE_THREADS") or os.cpu_count() or 1)
    dr.set_thread_count(max(1, threads))
    if warning and not _state.get("warned"):
        warnings.warn(warning, RuntimeWarning, stacklevel=2)
        _state["warned"] = True
    mi_v, dr_v = _versions()
    _state["variant"] = variant
    _state["info"] = {
        "variant": variant,
        "libllvm": llvm.get("path") if variant == "llvm_ad_rgb" else None,
        "libllvm_version": llvm.get("version") if variant == "llvm_ad_rgb" else None,
        "reason": llvm.get("reason"),
        "mitsuba": mi_v,
        "drjit": dr_v,
        "threads": dr.thread_count(),
    }
    return variant


def variant_info() -> dict:
    """{'variant', 'libllvm', 'libllvm_version', 'reason', 'mitsuba', 'drjit', 'threads'}; selects first if needed."""
    if "info" not in _state:
        select_variant()
    return dict(_state["info"])
