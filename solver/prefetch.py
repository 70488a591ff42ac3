"""Software prefetch for the half-pair passes (step.py, artificial_stress.py): hints that
bring into cache the lines a pass will read a few particles ahead.

Out of the last-level cache, the pair passes slowed by a quarter per particle (force pass
164 → 225 ns at 25k → 400k particles, one thread, Zen 5), while the per-particle passes did not.
Not the neighbour window (two cuts with 2.3k and 5.3k particles per cell row cost the same) but
the number of streams: a pass reads ~25 rows of each particle, and a throw-away read of k rows
of 96 MB in all, one thread, gave 18–19 GB/s at 8 rows and 7.5 / 10.4 / 6.6 GB/s at 12 / 24 /
32, but 20.7 / 22.1 / 21.3 GB/s with each row prefetched 64 elements ahead. So, at particle i,
each pass hints, `distance` particles ahead (the gradient and smoothing passes read packed
rows, packed.py, and hint the lines of those; the force pass reads field rows):

- every 8th i (8 float64 to a line, so every line once), the rows it reads of i (a packed
  row: its lines, at every i);
- as often, the same rows of the last j of i's list plus `distance`: particles sorted by cell
  (neighbours.cell_order) put a half list's j in i's line of cells (a row, or a column for a
  body wider than high: neighbours.G_ORDER) and the next one, so the j side is a second front
  a line of cells ahead of i, whose lines no hardware stream has fetched yet;
- the first lines of i + distance's list rows (~13 of 28 entries used in the step list).

Measured in one process, alternating (bench/prefetch_ab.py, docs/performance.md): +8 to +12 %
PU/s at 100k and 400k particles, +1 to +5 % at 25k, −1.5 % at 4.8k. Written out in each pass
(the same few lines three times): the same hints behind helpers measured slower, on/off
0.91–0.96 at 25k and 0.96–1.04 at 400k with `inline="always"` ones, 0.86 / 0.91 with one
plain `@njit` helper for the two fronts (a noisy hour), against 1.01–1.16 and 1.10–1.12 inline.
`prefetch` is LLVM's `llvm.prefetch` (read, high locality, data) on one element's address: it
never faults and changes no result (tests/solver/test_prefetch.py).
"""

import functools
from pathlib import Path

from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

# LLVM's IR types as Numba's code generator holds them (architecture.md: the solver imports
# numpy and numba only)
ir = cgutils.ir


@intrinsic
def prefetch(typingctx, arr, idx):
    """Hint the cache line holding arr[idx] (an integer or a tuple of integers) into cache."""
    sig = types.void(arr, idx)

    def codegen(context, builder, signature, args):
        aryty, idxty = signature.args
        ary = context.make_array(aryty)(context, builder, args[0])
        if isinstance(idxty, types.BaseTuple):
            inds = cgutils.unpack_tuple(builder, args[1], len(idxty))
            inds = [
                context.cast(builder, v, t, types.intp) for v, t in zip(inds, idxty, strict=True)
            ]
        else:
            inds = [context.cast(builder, args[1], idxty, types.intp)]
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, inds, wraparound=False)
        i8p = ir.IntType(8).as_pointer()
        i32 = ir.IntType(32)
        fnty = ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0i8")
        builder.call(fn, [builder.bitcast(ptr, i8p), i32(0), i32(3), i32(1)])
        return context.get_dummy_value()

    return sig, codegen


# Particles ahead of the current one. 32, 64 and 128 gave the same gain (in one process,
# alternating: docs/performance.md): 64 particles are ~10 µs of a pair pass, far more than a
# memory latency, and the ~25 rows' lines they hint (~13 kB) far less than the L2 holds.
PREFETCH_DISTANCE = 64
# Inside the last-level cache the hints only cost instructions (−1.5 % at 4.8k particles, 5 MB
# of arrays; +1 to +5 % at 25k, 27 MB in a 32 MiB L3; +8 to +12 % at 100k and 400k, 105 and
# 420 MB): a run hints only when its arrays do not fit (`prefetch_distance`).
LLC_FALLBACK_BYTES = 32 * 1024 * 1024


@functools.cache
def last_level_cache_bytes() -> int:
    """The largest data or unified CPU cache of cpu0 (Linux sysfs), LLC_FALLBACK_BYTES where
    it cannot be read."""
    best = 0
    for d in Path("/sys/devices/system/cpu/cpu0/cache").glob("index*"):
        try:
            if (d / "type").read_text().strip() == "Instruction":
                continue
            size = (d / "size").read_text().strip().upper()
        except OSError:
            continue
        scale = {"K": 1024, "M": 1024**2, "G": 1024**3}.get(size[-1:], 1)
        try:
            best = max(best, int(size.rstrip("KMG")) * scale)
        except ValueError:
            continue
    return best or LLC_FALLBACK_BYTES


def prefetch_distance(*arrays) -> int:
    """The distance a run whose step streams `arrays` (state, work, the lists) uses:
    PREFETCH_DISTANCE where they do not fit in the last-level cache together, else 0."""
    return PREFETCH_DISTANCE if sum(a.nbytes for a in arrays) > last_level_cache_bytes() else 0


@njit(cache=True)
def prefetch_columns(state, state_rows, work, work_rows, k):
    """Prefetch element k of the given rows of state and work (one line each)."""
    for r in state_rows:
        prefetch(state, (r, k))
    for r in work_rows:
        prefetch(work, (r, k))
