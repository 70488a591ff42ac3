"""The LLVM fast-math flags of the pair loops (step.py and the pair helpers they inline).

`contract` (fused multiply–add), `arcp` (x/y as x·(1/y)), `reassoc` (sums may be reordered,
which a vectorised loop over neighbours needs) and `nsz` (the sign of a zero result is not
kept): each changes a result only at round-off. The pair loops are scalar all the same: the
half-pair passes scatter into j, and Numba's default error model tests every division for a
zero divisor, a branch that keeps any loop calling a dividing helper scalar (gather-only
full-list passes, vectorised, did not pay: bench/gather_vectorised.py, docs/performance.md).
Deliberately not `nnan` / `ninf`: a NaN or an inf must still propagate and compare as IEEE
says, because the driver's checks (driver.py, Δt collapse in chunk.py) find an instability by
it. Measured on the default Ti6Al4V draft cut, one thread, half-pair passes: +20 % PU/s
(docs/performance.md).
"""

PAIR_FASTMATH = {"contract", "arcp", "reassoc", "nsz"}
