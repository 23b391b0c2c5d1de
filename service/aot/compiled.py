"""Which code runs a compiled kernel: numba's JIT, or a build made ahead of time for exactly these sources.

Every kernel of the controller and estimator is declared with `@compiled` in one of `KERNEL_MODULES`. By
default that is `numba.njit(cache=True)`: the JIT costs the service ~58 MB to import and ~46 MB more to set
up its CPU target on the first cached kernel, resident for the process's life. `auv-npc kernels build`
compiles the same functions once (numba.pycc, on the machine that will run them) into one CPython extension
that loads with numpy alone; while it is in `kernels_dir()` and was built from these very sources (its name
carries their hash), `@compiled` returns its functions and the service never imports numba. A kernel the
build did not export (one only compiled code calls) stays its Python function: the build's callers carry
their own compiled copy of it. Bit for bit the same floats either way (tests/service/aot).
"""

from __future__ import annotations

import functools
import hashlib
import importlib.machinery
import importlib.util
import os
import platform
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from types import ModuleType
from typing import TypeVar

import numpy as np

F = TypeVar("F", bound=Callable[..., object])

KERNEL_MODULES: tuple[str, ...] = (
    "auv_npc.service.control.history",
    "auv_npc.service.control.kernel",
    "auv_npc.service.control.physics",
    "auv_npc.service.control.rls_kernel",
    "auv_npc.service.control.timing",
    "auv_npc.service.estimation.kalman",
    "auv_npc.service.estimation.linalg",
)
DIR_VARIABLE = "AUV_NPC_KERNELS_DIR"
_PREFIX = "auv_npc_kernels_"
_PACKAGE_ROOT = Path(__file__).resolve().parents[2]  # auv_npc/ (service/aot/compiled.py)


def kernels_dir() -> Path:
    """Where builds live: $AUV_NPC_KERNELS_DIR, else the user's cache ($XDG_CACHE_HOME or ~/.cache)."""
    explicit = os.environ.get(DIR_VARIABLE)
    if explicit:
        return Path(explicit)
    cache = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(cache) / "auv-npc" / "kernels"


def _source_of(module: str) -> bytes:
    """Read from the file, not found by import: finding a module imports its package, whose kernels would
    ask for the build while this is still looking for it."""
    return _PACKAGE_ROOT.joinpath(*module.split(".")[1:]).with_suffix(".py").read_bytes()


def key_of(machine: str, sources: Iterable[tuple[str, bytes]]) -> str:
    """The build's name for these (module, source) pairs on this machine (`machine_identity`)."""
    digest = hashlib.sha256(machine.encode())
    for module, text in sources:
        digest.update(f"{module}\0{len(text)}\0".encode() + text)  # lengths: no two splits hash alike
    return digest.hexdigest()[:16]


def machine_identity() -> str:
    """numpy's version (the build links against its C API) and the CPU's architecture and feature flags (it
    is compiled for this CPU: a cache directory moved to another computer must not run it there)."""
    flags = ""
    try:
        with open("/proc/cpuinfo") as cpuinfo:
            flags = next((line for line in cpuinfo if line.startswith(("flags", "Features"))), "")
    except OSError:
        pass  # not Linux: the architecture alone
    return f"numpy {np.__version__} {platform.machine()} {flags.strip()}"


@functools.cache
def sources_key() -> str:
    """The key of every kernel module's source, this file's and the builder's, on this machine: any change,
    and an old build no longer matches."""
    modules = (*KERNEL_MODULES, __name__, "auv_npc.service.aot.build")
    return key_of(machine_identity(), ((m, _source_of(m)) for m in modules))


def module_name(key: str) -> str:
    return _PREFIX + key


def built_path(directory: Path, key: str) -> Path:
    return directory / (module_name(key) + importlib.machinery.EXTENSION_SUFFIXES[0])


def export_name(func: Callable[..., object]) -> str:
    """A kernel's name in the build: its module's path and its own, unique across `KERNEL_MODULES`."""
    return func.__module__.removeprefix("auv_npc.").replace(".", "_") + "__" + func.__name__


@functools.cache
def ahead_of_time() -> ModuleType | None:
    """The build for these sources, loaded once per process; None (the JIT) where there is none, or where it
    does not load (named on stderr: a broken build must not keep the service from flying)."""
    key = sources_key()
    path = built_path(kernels_dir(), key)
    if not path.is_file():
        return None
    try:
        spec = importlib.util.spec_from_file_location(module_name(key), path)
        if spec is None or spec.loader is None:
            raise ImportError("not an extension module")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    except (ImportError, OSError) as exc:
        print(f"auv-npc: the kernels built at {path} do not load ({exc}); using numba's JIT", file=sys.stderr)
        return None
    return module


def compiled(func: F) -> F:
    """`numba.njit(cache=True)`, or the ahead-of-time build's copy of func when there is a build."""
    build = ahead_of_time()
    if build is not None:
        return getattr(build, export_name(func), func)  # type: ignore[no-any-return]
    from numba import njit

    return njit(cache=True)(func)  # type: ignore[no-any-return]


def in_use() -> str:
    """What runs the kernels in this process: "ahead-of-time <path>" or "numba-jit"."""
    build = ahead_of_time()
    return "numba-jit" if build is None else f"ahead-of-time {build.__file__}"
