"""Per-particle copies for two of the half-pair passes (step.gradient_half_block,
artificial_stress.smoothed_stress_block): what a pass reads of the j side of its pairs, and
the sums it adds to it, one row per particle.

The solver's arrays hold one row per field (state[X], work[LXX], …), so a pair loop that reads
6 fields of j and adds to 4–7 touches 10–13 cache lines of j per pair (fewer where the js of
neighbouring pairs share lines: the particles are in cell order). Before its pair loop each of
these passes copies the fields it reads into its columns of one row per particle (`pack`),
sums into that row's second line, and copies the sums back into `work` after it: 2 lines of j
per pair. The copies are of values and the sums are added in the same order, so each pass
block's sums are the field rows' to the last bit. Whether a whole step is depends on the
compiled code around the blocks as well: under the pair passes' fast-math flags LLVM may
evaluate the same expression another way in another context (one block called inline in the
gradient pass put M_i one rounding apart at ~15 % of the particles). With the choice the
passes make, runs give the field-row code's records to the last bit (docs/performance.md
says which runs were checked: bench/revision_ab.py's, the draft L9, a two-block whole cut).

The force pass reads 16 fields of j and adds to 7; packed the same way it ran 3–12 % slower
(the copy of 16 rows, ~1.5 ms a step at 100k particles, cost more than the gathers saved),
so it reads the field rows. The rows are scratch: each pass packs them afresh
(tests/solver/test_packed.py). A row is ROW_WIDTH float64 = 128 bytes, two 64-byte lines,
and the buffer's rows start on a line (`pair_buffer`): inputs in columns 0–5, sums in SUM0….
"""

import numpy as np
from numba import njit, prange

from solver import fields as f

ROW_WIDTH = 16
SUM0 = 8  # the first column of the sums: SUM0 + q is the pass's sum q
LINE_BYTES = 64

# the fields each pass reads of j, in their order in its packed columns 0…
GRADIENT_INPUTS = (f.X, f.Y, f.VX, f.VY, f.MASS, f.RHO)  # step.gradient_half_block
G_X, G_Y, G_VX, G_VY, G_MASS, G_RHO = range(len(GRADIENT_INPUTS))
SMOOTHING_INPUTS = (f.MASS, f.RHO, f.P, f.SXX, f.SYY, f.SXY)  # artificial_stress
S_MASS, S_RHO, S_P, S_SXX, S_SYY, S_SXY = range(len(SMOOTHING_INPUTS))


def pair_buffer(n: int) -> np.ndarray:
    """An n × ROW_WIDTH float64 buffer whose rows start on a 64-byte line."""
    raw = np.zeros(n * ROW_WIDTH + LINE_BYTES // 8)
    skip = (-raw.ctypes.data % LINE_BYTES) // 8
    return raw[skip : skip + n * ROW_WIDTH].reshape(n, ROW_WIDTH)


@njit(cache=True, fastmath=False, parallel=True)
def pack(state, pk, rows):
    """The fields `rows` of state of every particle into pk's columns 0… (the j side of a
    pair reaches every particle)."""
    for i in prange(state.shape[1]):
        for q in range(len(rows)):
            pk[i, q] = state[rows[q], i]


@njit(cache=True, fastmath=False)
def unpack_sums(pk, work, rows, lo, hi):
    """The sums of the particles lo ≤ i < hi from pk into their field rows `rows` of work."""
    for i in range(lo, hi):
        for q in range(len(rows)):
            work[rows[q], i] = pk[i, SUM0 + q]
