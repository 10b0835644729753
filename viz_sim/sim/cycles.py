"""The processor's cycle counter, read from compiled code: what ``viz-sim bench --profile`` splits
the step's wall time by (LLVM's ``llvm.readcyclecounter``: RDTSC on x86-64, CNTVCT on AArch64; it
counts at a constant rate, so only the ratios between the stages are used, never the rate).

The step reads it only when its ``profile`` setting is on (:mod:`viz_sim.sim.step`)."""

from __future__ import annotations

import time

from llvmlite import ir
from numba import types
from numba.core import cgutils, config
from numba.extending import intrinsic


@intrinsic
def _readcyclecounter(typingctx):
    def codegen(context, builder, signature, args):
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.IntType(64), []),
                                            "llvm.readcyclecounter")
        return builder.call(fn, [])

    return types.int64(), codegen


if config.DISABLE_JIT:  # (the step as plain Python, NUMBA_DISABLE_JIT=1: nanoseconds stand in)
    def cycles() -> int:
        """The counter now: here, perf_counter's nanoseconds."""
        return time.perf_counter_ns()
else:
    #: the cycle counter now (int64), in compiled code
    cycles = _readcyclecounter
