"""How the physics is compiled: every formula is a numba function of scalars, written once.

The step loop (:mod:`viz_sim.sim.step`) calls these functions for one aircraft at a time; array
callers (profiles, the fleet builder, reports, tests, ``bada/make_fleet.py``) reach the very same
functions through :func:`elementwise`, which loops them over broadcast numpy arrays.

``NUMBA_DISABLE_JIT=1`` runs all of it as plain Python (the readable reference, and the way in for a
debugger): :func:`jit` then returns the function itself and :func:`elementwise` a Python loop.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import os
import sys
import threading
import types
from pathlib import Path

import numpy as np
from numba import config, njit

#: fast-math flags that keep results bit-reproducible: no no-NaN/no-Inf assumptions (NaN marks
#: "no clearance" in the state), and no reassociation, reciprocal or FMA contraction, whose effect
#: depends on what LLVM inlines: with them a function freshly compiled in one process and the same
#: function loaded from numba's cache in another gave results 1 ulp apart (a Monte Carlo on Dask
#: workers then differed from the same study in-process). Without them the step is as fast (A/B).
FAST = frozenset({"nsz", "afn"})


def record_view(a: np.ndarray) -> np.ndarray:
    """A structured array as compiled code is handed it: a plain ndarray, whose numba type the
    dispatcher reads in C (a recarray's attribute lookups are Python: about 3 us an argument on
    every call, a step's wrapper paid some 30 us); a recarray under ``NUMBA_DISABLE_JIT``, where
    plain Python reads ``a[i].field`` from numpy's record items. Python code indexes fields
    (``a["lat"]``), which both allow."""
    return a.view(np.recarray) if config.DISABLE_JIT else a.view(np.ndarray)


def jit(fn=None, *, inline: str = "never", parallel: bool = False, nrt: bool = False):
    """``njit`` with the project's options: cached, numpy's error model (x/0 -> inf, no exception),
    FAST math. ``inline="always"`` inlines a small function into its callers' IR; ``parallel``: a
    ``prange`` loop over the threads.

    ``nrt``: numba's reference counting of arrays, needed only by a function that makes an array.
    Without it (the default: a formula reads arrays but makes none) the function holds the arrays it
    is handed without counting them. Counted, every call of a function that takes arrays adds one to
    each array's count on entry and takes it off on exit: atomic operations, 40-56 ns of the 77-93 ns
    a declination cost counted (its table is four arrays; 37 ns uncounted)."""
    def wrap(f):
        if parallel:  # (njit rejects inline with parallel; a parallel loop is never inlined)
            return njit(cache=True, error_model="numpy", fastmath=set(FAST), parallel=True)(f)
        return njit(cache=True, error_model="numpy", fastmath=set(FAST), inline=inline, _nrt=nrt)(f)
    return wrap(fn) if fn is not None else wrap


#: whether this process flies on one core without numba's threads (:func:`one_core`)
_ONE_CORE = [False]


def on_one_core() -> bool:
    """Whether the parallel kernels' one-core twins (:func:`one_core_twin`) are to be called now."""
    return _ONE_CORE[0]


@contextlib.contextmanager
def one_core():
    """While inside: this process flies on one core and calls the parallel kernels' one-core twins,
    so numba's OpenMP threads never start here. A process whose OpenMP has started cannot be forked
    (numba ends the child), and a study that shares its chunks with forked workers flies its own
    chunks this way (:mod:`viz_sim.jobs.processes`); numba's own thread count cannot be set to one
    without starting them. Process-wide, as numba's thread count is."""
    before, _ONE_CORE[0] = _ONE_CORE[0], True
    try:
        yield
    finally:
        _ONE_CORE[0] = before


def one_core_twin(kernel):
    """The parallel ``kernel`` compiled once more without threads (its ``prange`` loops run as
    ``range``): the same code, the same options, cached under its own name (``<name>_one_core``) so
    the two never share numba's cache entries. Plain Python under ``NUMBA_DISABLE_JIT``."""
    f = getattr(kernel, "py_func", None)
    if f is None or config.DISABLE_JIT:
        return kernel
    twin = types.FunctionType(f.__code__, f.__globals__, f.__name__ + "_one_core", f.__defaults__, f.__closure__)
    twin.__qualname__, twin.__module__, twin.__doc__ = f.__qualname__ + "_one_core", f.__module__, f.__doc__
    options = {k: v for k, v in kernel.targetoptions.items() if k not in ("parallel", "nopython")}
    return njit(cache=True, **options)(twin)


_TWINS: dict = {}


def for_cores(kernel):
    """The parallel ``kernel`` as this process flies now: itself, or inside :func:`one_core` its
    one-core twin (:func:`one_core_twin`, made at its first use)."""
    if not _ONE_CORE[0]:
        return kernel
    twin = _TWINS.get(kernel)
    if twin is None:
        twin = _TWINS[kernel] = one_core_twin(kernel)
    return twin


_LOOPS: dict = {}


def _compiled_loop(fn, src: str):
    """The function ``loop`` of the generated source ``src`` (which calls ``fn``), compiled.

    numba caches on disk only functions of a source file, so the source is written as a module
    beside numba's cache (in its folder, which is keyed by the package's source: never stale) that
    imports ``fn`` by name; then a loop compiles once, not once a process. Functions that are not
    module-level (or with ``NUMBA_DISABLE_JIT``) get the loop built in memory, compiled per process.
    """
    py = getattr(fn, "py_func", fn)
    folder = config.CACHE_DIR
    named = folder and "<locals>" not in py.__qualname__ and getattr(sys.modules.get(py.__module__), py.__name__,
                                                                     None) is fn
    if config.DISABLE_JIT or not named:
        scope = {"fn": fn}
        exec(src, scope)  # noqa: S102 - generated from the arity only
        return scope["loop"] if config.DISABLE_JIT else njit(error_model="numpy", fastmath=set(FAST))(scope["loop"])
    text = (f"from numba import njit\nfrom {py.__module__} import {py.__name__} as fn\n\n\n"
            f"@njit(cache=True, error_model='numpy', fastmath=set({sorted(FAST)!r}))\n{src}")
    name = "loop_" + hashlib.sha256(text.encode()).hexdigest()[:16]
    path = Path(folder) / "loops" / f"{name}.py"
    if not path.exists() or path.read_text() != text:
        path.parent.mkdir(parents=True, exist_ok=True)
        # (atomic: processes, and threads of one, may write it at once; each its own temporary file)
        tmp = path.with_suffix(f".{os.getpid()}.{threading.get_ident()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    spec = importlib.util.spec_from_file_location(f"viz_sim_{name}", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # (numba's cache finds a function's globals through its module)
    spec.loader.exec_module(module)
    return module.loop


def _loop(fn, n_in: int, n_out: int):
    """A compiled loop ``loop(a0..a{n-1}, o0..o{m-1})`` calling ``fn`` elementwise on 1-D arrays,
    built from source once per (function, arity) (:func:`_compiled_loop`: cached on disk)."""
    key = (fn, n_in, n_out)
    if key not in _LOOPS:
        args = ", ".join(f"a{k}" for k in range(n_in))
        outs = ", ".join(f"o{k}" for k in range(n_out))
        call = f"fn({', '.join(f'a{k}[i]' for k in range(n_in))})"
        body = (f"        r = {call}\n" + "".join(f"        o{k}[i] = r[{k}]\n" for k in range(n_out))
                if n_out > 1 else f"        o0[i] = {call}\n")
        _LOOPS[key] = _compiled_loop(fn, f"def loop({args}, {outs}):\n    for i in range(a0.size):\n{body}")
    return _LOOPS[key]


def elementwise(fn, n_out: int = 1, dtypes=None, defaults=()):
    """Wrap a compiled scalar function for numpy arrays (broadcasting its arguments).

    Returns a function of arrays giving one array (``n_out == 1``) or a tuple of ``n_out`` arrays,
    each of the broadcast shape (0-d for scalar inputs). ``dtypes``: the outputs' dtypes (float);
    ``defaults``: values of the last arguments when they are left out (e.g. ``dT_ISA = 0``).
    """
    dtypes = dtypes or (float,) * n_out
    n_args = fn.py_func.__code__.co_argcount if hasattr(fn, "py_func") else fn.__code__.co_argcount

    def wrapper(*args):
        missing = n_args - len(args)
        if missing < 0 or missing > len(defaults):
            raise TypeError(f"{wrapper.__name__} takes {n_args} arguments ({len(defaults)} optional)")
        args = args + tuple(defaults[len(defaults) - missing:]) if missing else args
        arrs = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in args))
        shape = arrs[0].shape
        flat = [np.array(a).reshape(-1) for a in arrs]  # (copies: broadcast views are read-only)
        outs = [np.empty(flat[0].size, dtype=d) for d in dtypes]
        if flat[0].size:
            _loop(fn, len(flat), n_out)(*flat, *outs)
        res = tuple(o.reshape(shape) for o in outs)
        return res[0] if n_out == 1 else res

    wrapper.__name__ = getattr(fn, "__name__", "elementwise").removesuffix("_s")
    wrapper.__doc__ = f"Array form of :func:`{wrapper.__name__}` (elementwise, broadcasting).\n\n" + (
        getattr(fn, "__doc__", "") or "")
    return wrapper


def _row_loop(fn, n_in: int, n_out: int, with_glob: bool):
    key = ("row", fn, n_in, n_out, with_glob)
    if key not in _LOOPS:
        args = ", ".join(f"a{k}" for k in range(n_in))
        outs = ", ".join(f"o{k}" for k in range(n_out))
        head = "co, gv, i" if with_glob else "co, i"
        call = f"fn({head}, {', '.join(f'a{k}[i]' for k in range(n_in))})"
        body = (f"        r = {call}\n" + "".join(f"        o{k}[i] = r[{k}]\n" for k in range(n_out))
                if n_out > 1 else f"        o0[i] = {call}\n")
        _LOOPS[key] = _compiled_loop(fn, f"def loop(co, gv, {args}, {outs}):\n    for i in range(o0.size):\n{body}")
    return _LOOPS[key]


def broadcast_rows(coef, *args):
    """``(coef, n)``: the number of elements of a per-aircraft call, and a coefficient table with
    one row per element (a one-row table is repeated, as numpy would broadcast it)."""
    if len(coef) != 1:
        return coef, len(coef)
    n = max([1] + [int(np.size(a)) for a in args])
    if n > 1:
        coef = coef.take(np.zeros(n, dtype=np.intp))
    return coef, n


def per_aircraft(fn, n_out: int = 1, with_glob: bool = False, dtypes=None, defaults=()):
    """Wrap a compiled function ``fn(co, [gv,] i, *scalars)`` of aircraft ``i`` of a coefficient
    table for arrays: the wrapper takes ``(coef, [glob,] *arrays)`` (a :class:`Coefficients` with
    one row per element and, with ``with_glob``, the :class:`GlobalValues`) and broadcasts the
    arrays to ``len(coef)``. Integer and boolean arrays keep their kind (codes index tables);
    ``defaults``: values of the last arguments when they are left out."""
    dtypes = dtypes or (float,) * n_out
    code = fn.py_func.__code__ if hasattr(fn, "py_func") else fn.__code__
    n_args = code.co_argcount - (3 if with_glob else 2)

    def wrapper(coef, *args):
        gv = None
        if with_glob:
            gv, args = args[0].table()[0], args[1:]
        missing = n_args - len(args)
        if missing < 0 or missing > len(defaults):
            raise TypeError(f"{wrapper.__name__} takes {n_args} arrays ({len(defaults)} optional)")
        args = args + tuple(defaults[len(defaults) - missing:]) if missing else args
        coef, n = broadcast_rows(coef, *args)
        arrs = []
        for a in args:
            a = np.asarray(a)
            a = a.astype(np.int64) if a.dtype.kind in "iub" else a.astype(float)
            arrs.append(np.array(np.broadcast_to(a, (n,))))
        outs = [np.empty(n, dtype=d) for d in dtypes]
        if n:
            _row_loop(fn, len(arrs), n_out, with_glob)(coef.table(), gv, *arrs, *outs)
        return outs[0] if n_out == 1 else tuple(outs)

    wrapper.__name__ = getattr(fn, "__name__", "per_aircraft").removesuffix("_s")
    wrapper.__doc__ = f"Array form of :func:`{wrapper.__name__}` (one element per aircraft).\n\n" + (
        getattr(fn, "__doc__", "") or "")
    return wrapper
