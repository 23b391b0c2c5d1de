"""Build the kernels ahead of time: exercise them as the service's warm-up does, then compile each one the
service calls from Python, at the signature it was called with, into one extension (numba.pycc).

numba's pycc is the compiler here (deprecated upstream, still shipped in numba 0.68; its modules need only
numpy at run time). It needs a C compiler and links for this machine's CPU, as the JIT does: build on the
computer that will run the service.
"""

from __future__ import annotations

import importlib
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from auv_npc.service.aot.compiled import (
    KERNEL_MODULES,
    ahead_of_time,
    built_path,
    export_name,
    module_name,
    sources_key,
)


@dataclass(frozen=True)
class Exports:
    """What the build holds: `(name, signature, function)` compiled, and the kernels it leaves to their
    compiled callers (called only from compiled code, or at more than one signature)."""

    compiled: tuple[tuple[str, object, Callable[..., object]], ...]
    left: tuple[str, ...]


class BuildError(ValueError):
    """The build cannot be made here (no C compiler, kernels already loaded from a build): one line."""


def exercise() -> None:
    """Call every kernel the way the service's start-up warm-up does, so each records its signature."""
    from auv_npc.service.control.kernel import warm_up
    from auv_npc.service.estimation.kalman import warm_up as warm_up_estimator

    warm_up()
    warm_up_estimator()


def exports() -> Exports:
    """The exercised kernels of `KERNEL_MODULES` (JIT dispatchers), each at the one signature it ran at."""
    from numba.core.registry import CPUDispatcher

    chosen: list[tuple[str, object, Callable[..., object]]] = []
    left: list[str] = []
    for name in KERNEL_MODULES:
        for attribute, value in vars(importlib.import_module(name)).items():
            if not isinstance(value, CPUDispatcher) or value.__module__ != name:
                continue
            if len(value.signatures) == 1:
                chosen.append((export_name(value.py_func), value.signatures[0], value.py_func))
            else:
                left.append(f"{name.rsplit('.', 1)[-1]}.{attribute}")
    return Exports(tuple(chosen), tuple(left))


def build(directory: Path, say: Callable[[str], None]) -> Path:
    """Compile the build for these sources into `directory` (kept if already there); stale builds go."""
    key = sources_key()
    target = built_path(directory, key)
    if target.is_file():
        say(f"already built for these sources: {target}")
        return target
    if ahead_of_time() is not None:
        raise BuildError("kernels are already loaded from a build in this process")
    say("exercising the kernels as the service's warm-up does (numba's JIT, from its cache)")
    exercise()
    found = exports()
    say(f"compiling {len(found.compiled)} kernels ahead of time (~15 s); left to their callers: "
        + (", ".join(found.left) or "none"))  # fmt: skip
    directory.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=directory) as scratch:
        made = _compile(found, key, Path(scratch))
        os.replace(made, target)  # never a half-written build where the service looks
    for stale in directory.glob(module_name("*")):
        if stale != target:
            stale.unlink()
            say(f"removed a build of other sources: {stale.name}")
    say(f"built: {target} ({target.stat().st_size / 1e6:.1f} MB)")
    return target


def _compile(found: Exports, key: str, scratch: Path) -> Path:
    import llvmlite.binding
    from numba.pycc import CC

    cc = CC(module_name(key))
    cc.output_dir = str(scratch)
    cc.output_file = built_path(scratch, key).name
    cc.target_cpu = llvmlite.binding.get_host_cpu_name()  # as the JIT does: the same instructions, floats
    for name, signature, function in found.compiled:
        cc.export(name, signature)(function)
    try:
        cc.compile()
    except Exception as exc:
        raise BuildError(f"the C compiler failed ({type(exc).__name__}: {exc}); is one installed?") from exc
    return built_path(scratch, key)
