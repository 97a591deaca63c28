"""The first run on a machine, said before it happens.

The solvers' hot loops are numba kernels compiled to machine code on first use and kept on
disk (``cache=True``: a folder of ``solvers/__pycache__/numba`` or ``$NUMBA_CACHE_DIR`` named by the
digest of the solvers' source, solvers/__init__.py), so only the first run on
a machine (or after the solvers changed) pays for the compilation, and a modal run computes
its catenary's modes once and keeps them in the mode cache (``$WORKBENCH_MODE_CACHE``).
Before either happens, one line on stderr says what is about to take a while and roughly how
long on this machine; afterwards the time it took is kept apart from the run's wall time
(``simulate``) and from the study's progress ETA (the study warms up before its bar starts).

Whether a kernel is compiled already is read from numba's on-disk index (an entry for this
machine's code generator and the kernel's current bytecode); which kernels a solver uses is
found by walking the names its warm-up function refers to, through ``solvers`` modules.
"""
from __future__ import annotations

import hashlib
import sys
import time
import types

# Calibration of the compile-time estimate (``python -m workbench.firstrun`` measures it):
# compiling a kernel took COMPILE_PER_PROBE x (its bytecode size, its inlined callees' included,
# in bytes) x (the time of ``_probe_s``'s pure-Python loop, measured beside the compile). Measured
# on the 2-core development machine, 2026-12-21, shared with other processes: the FE kernels
# (26, 18722 bytes) 0.058 both at a load average of ~7 (76 s; 0.116 with the loop half as long,
# 35 ms) and of ~25 (376 s, probe 349 ms); the modal solver's further 11 (14780 bytes) 0.075
# (78 s, half loop) and 0.11 (543 s, probe 333 ms). The probe's time carries the machine's speed
# and its load into the estimate; the spread of the constant (0.058-0.11) is its accuracy.
COMPILE_PER_PROBE = 0.07


def _dispatcher_type():
    from numba.core.dispatcher import Dispatcher

    return Dispatcher


def kernels(root) -> list:
    """The cached numba kernels that ``root`` (a function, e.g. ``solvers.fe.warm_up``) may call:
    every name its code (and nested code) refers to, followed through ``solvers`` functions,
    kernels, classes (their methods) and modules."""
    Dispatcher = _dispatcher_type()
    seen: set[int] = set()
    found: dict[int, object] = {}
    stack = [root]
    while stack:
        f = stack.pop()
        if not isinstance(f, Dispatcher):
            f = getattr(f, "__wrapped__", f)      # functools.lru_cache
        if id(f) in seen:
            continue
        seen.add(id(f))
        if isinstance(f, Dispatcher):
            found[id(f)] = f
            py = f.py_func
        elif isinstance(f, types.FunctionType):
            py = f
        elif isinstance(f, type) and f.__module__.startswith("solvers"):    # its methods (e.g. Pencil's)
            stack += [getattr(m, "__func__", getattr(m, "fget", m)) for m in vars(f).values()]
            continue
        else:
            continue
        if not (py.__module__ or "").startswith("solvers"):
            continue
        codes, names = [py.__code__], set()
        while codes:
            co = codes.pop()
            names.update(co.co_names)
            codes += [c for c in co.co_consts if isinstance(c, types.CodeType)]
        g = py.__globals__
        for name in names:
            obj = g.get(name)
            if isinstance(obj, types.ModuleType):
                if obj.__name__.startswith("solvers"):
                    stack += [getattr(obj, n) for n in names if hasattr(obj, n)]
            elif obj is not None:
                stack.append(obj)
    # a kernel inlined into its callers (inline="always") has no machine code of its own to cache
    return [d for d in found.values() if getattr(d, "_cache", None) is not None
            and hasattr(d._cache, "_cache_file") and d.targetoptions.get("inline") != "always"]


def _cached(d) -> bool:
    """Whether numba's disk cache holds machine code of kernel ``d`` for this machine and its
    current source (numba's index, as its ``Cache.load_overload`` reads it: an entry keyed by
    this machine's code generator and the kernel's bytecode hash). Where numba's internals
    differ from 0.68's, nothing can be told: counted as compiled, so nothing is announced."""
    try:
        index = d._cache._cache_file._load_index()     # {} when missing or stale
        magic = d.targetctx.codegen().magic_tuple()
        code = hashlib.sha256(d.py_func.__code__.co_code).hexdigest()
        return any(k[1] == magic and k[2][0] == code for k in index)
    except Exception:
        return True


def cold_kernels(root) -> list:
    """The kernels ``root`` calls that are not compiled on this machine yet."""
    return [d for d in kernels(root) if not _cached(d)]


def _size(d) -> int:
    """Bytecode bytes of a kernel and of the kernels inlined into it (compiled with it)."""
    Dispatcher = _dispatcher_type()
    g = d.py_func.__globals__
    inlined = [o for n in d.py_func.__code__.co_names if isinstance(o := g.get(n), Dispatcher)
               and o.targetoptions.get("inline") == "always"]
    return len(d.py_func.__code__.co_code) + sum(len(o.py_func.__code__.co_code) for o in inlined)


def _probe_s() -> float:
    """Seconds of a fixed pure-Python loop now: this machine's speed under its present load."""
    t0 = time.perf_counter()
    acc = 0
    for i in range(200_000):     # tens of ms, longer on a loaded machine: it feels the load
        acc = (acc + i * i) % 1_000_003
    return time.perf_counter() - t0


def compile_estimate_s(cold: list) -> float:
    """Rough seconds to compile the kernels ``cold`` on this machine (``COMPILE_PER_PROBE``)."""
    return COMPILE_PER_PROBE * sum(_size(d) for d in cold) * _probe_s()


def about(seconds: float) -> str:
    """A rough duration: '~3 s', '~45 s', '~7 min'."""
    if seconds < 10:
        return f"~{max(1, round(seconds)):.0f} s"
    if seconds < 60:
        return f"~{5 * round(seconds / 5):.0f} s"
    return f"~{seconds / 60:.0f} min" if seconds >= 90 else f"~{seconds:.0f} s"


_WARM: set[int] = set()   # the warm-up roots this process has run


def say(text: str, stream=None) -> None:
    print(text, file=stream or sys.stderr, flush=True)


def compile_kernels(roots, warm, stream=None, load: bool = True) -> float:
    """Run ``warm()`` (which compiles or loads the kernels of the functions ``roots``); when
    some of them are not compiled on this machine yet, say so first, with an estimate
    (``load`` false: run it only then). Returns the seconds spent compiling (0.0 when every
    kernel came from the disk cache)."""
    if all(id(r) in _WARM for r in roots):     # this process has them loaded already
        return 0.0
    cold = list({id(d): d for r in roots for d in cold_kernels(r)}.values())
    if not cold:
        if load:
            warm()
            _WARM.update(id(r) for r in roots)
        return 0.0
    say(f"compiling the solver kernels ({len(cold)} numba functions; first run on this machine only, "
        f"{about(compile_estimate_s(cold))}; kept in numba's disk cache)", stream)
    t0 = time.perf_counter()
    warm()
    took = time.perf_counter() - t0
    _WARM.update(id(r) for r in roots)
    say(f"compiled the solver kernels in {took:.0f} s", stream)
    return took


def load_kernels(roots) -> None:
    """In a worker process: load the kernels from the disk cache (compiled by the parent)."""
    for f in roots:
        f()


def calibrate() -> None:
    """Measure ``COMPILE_PER_PROBE``: compile the FE and the modal kernels (point
    $NUMBA_CACHE_DIR at an empty folder first) and compare with the probe."""
    from solvers import fe, modal

    for name, root in (("fe", fe.warm_up), ("modal", modal.warm_up)):
        cold = cold_kernels(root)
        if not cold:
            print(f"{name}: every kernel is cached already; point NUMBA_CACHE_DIR at an empty folder")
            continue
        p0 = _probe_s()
        t0 = time.perf_counter()
        root()
        took = time.perf_counter() - t0
        probe = (p0 + _probe_s()) / 2
        size = sum(_size(d) for d in cold)
        print(f"{name}: {len(cold)} kernels, {size} bytes, compiled in {took:.1f} s, probe {probe * 1e3:.1f} ms: "
              f"COMPILE_PER_PROBE = {took / (size * probe):.3g}")


if __name__ == "__main__":
    calibrate()
