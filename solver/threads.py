"""How the compiled loop's threads wait, and how many of them a cut runs on.

A step is six short parallel regions (step.py). Between two regions GNU OpenMP's threads wait
for the next one; how they wait decides whether a second thread pays:

- spinning (libgomp's default: GOMP_SPINCOUNT = 300 000 polls, then sleep) hands the next
  region over in microseconds, but when another process holds a core the spinning thread
  steals the time its partner needs;
- sleeping (`OMP_WAIT_POLICY=passive`) costs a futex wake-up per region and per barrier.

Measured on the idle 2-core Intel Xeon test machine (2026-12-14, `bench/taylor_bar.py
--scale 4 --steps 400 --threads 2`, 22 151 particles, three runs each): passive 3.0–3.4e6
PU/s, active 4.07–4.12e6, libgomp default 3.97–4.16e6, GOMP_SPINCOUNT = 30 000 3.4–4.1e6,
10 000 2.6–3.2e6, 1 000 2.4–2.7e6; one thread 2.5–2.7e6. With a busy loop on the other core
(200 steps): passive 2.50e6, active 1.47e6, default 1.17e6, GOMP_SPINCOUNT = 3 000 2.11e6;
one thread 2.58e6. No fixed policy is best in both cases, so Kerf keeps libgomp's default
(spin, then sleep) and instead runs a cut on fewer threads while the rest of the machine is
busy: `CoreGauge` reads, before each compiled chunk, how many cores the other processes used
since the last chunk (Linux /proc/stat less this process's own CPU time) and the cut runs on
the cores left over. A user's own OMP_WAIT_POLICY or GOMP_SPINCOUNT is kept. (On the AMD
EPYC guests, sessions 19–20 in docs/performance.md: `active` raised the *paired* 4.8k
efficiency, but a cut running on two threads throughout was no faster with it, nor with a
spin of 10⁷ polls and the pool ended after each cut; what sets the 4.8k efficiency there is
how evenly the host runs the two vCPUs, bench/thread_balance.py.)

The number of *blocks* of the half-pair passes (the `side` rows, step.py) is fixed for the
whole run; only the number of threads executing them changes. Every sum of the step is
then evaluated in the same order whatever the thread count, so a cut's trajectory does not
depend on the load (the force and energy totals, prange reductions, differ by round-off).
"""

from __future__ import annotations

import os
import time

# libgomp reads these when Numba loads it (the first parallel call); nothing to set at import,
# the default (spin, then sleep) is the policy. The benchmarks record it.
WAIT_POLICY = os.environ.get("OMP_WAIT_POLICY", "libgomp default")

# A reading closer than this to the last one keeps the last decision: a chunk of a few
# milliseconds says nothing reliable about the load. The first decision is taken at the first
# call, over at least FIRST_INTERVAL_S since the gauge was made (it waits out the rest): a cut
# that starts beside a busy process should not spend its first chunk spinning against it.
MIN_INTERVAL_S = 0.2
FIRST_INTERVAL_S = 0.05  # five ticks of /proc/stat per core
# Another process counts as holding a core from this share of it on.
BUSY_CORE_SHARE = 0.5


def _machine_busy_s() -> float | None:
    """CPU seconds all processes (and the hypervisor's steal) have used since boot; None
    where /proc/stat is not there (not Linux): the gauge then never reduces the threads."""
    try:
        with open("/proc/stat", "rb") as fh:
            fields = fh.readline().split()
    except OSError:
        return None
    if not fields or fields[0] != b"cpu":
        return None
    # user nice system idle iowait irq softirq steal (guest is already in user)
    ticks = [int(v) for v in fields[1:9]]
    busy = sum(ticks) - ticks[3] - ticks[4]
    return busy / os.sysconf("SC_CLK_TCK")


def _own_cpu_s() -> float:
    t = os.times()
    return t.user + t.system


class CoreGauge:
    """The threads a cut may use now: the wanted count, less the cores the rest of the machine
    kept busy since the previous reading (at least one)."""

    def __init__(self, wanted: int, cores: int | None = None) -> None:
        self.wanted = max(1, int(wanted))
        self.cores = cores or os.cpu_count() or 1
        self.threads = self.wanted
        self.reduced_readings = 0  # readings that gave fewer threads than wanted
        self._decided = False
        self._last = self._read()

    @staticmethod
    def _read() -> tuple[float, float | None, float]:
        return time.monotonic(), _machine_busy_s(), _own_cpu_s()

    def others_busy_cores(self, now: tuple) -> float | None:
        """Cores the other processes used on average since the last reading."""
        wall = now[0] - self._last[0]
        if now[1] is None or self._last[1] is None or wall <= 0.0:
            return None
        others = (now[1] - self._last[1]) - (now[2] - self._last[2])
        return max(0.0, others / wall)

    def threads_now(self) -> int:
        """Threads for the next chunk (re-decided at most every MIN_INTERVAL_S)."""
        if self.wanted == 1:
            return 1
        now = self._read()
        if not self._decided and now[0] - self._last[0] < FIRST_INTERVAL_S:
            # the first chunk follows the set-up at once: wait out the first reading (once per
            # run, ≤ 50 ms, only for a run of ≥ PARALLEL_MIN_PARTICLES on several threads)
            time.sleep(FIRST_INTERVAL_S - (now[0] - self._last[0]))
            now = self._read()
        elif now[0] - self._last[0] < MIN_INTERVAL_S:
            return self.threads
        others = self.others_busy_cores(now)
        self._last = now
        self._decided = True
        if others is None:
            self.threads = self.wanted
        else:
            free = self.cores - int(others + 1.0 - BUSY_CORE_SHARE)  # others ≥ ½ core: taken
            self.threads = max(1, min(self.wanted, free))
        if self.threads < self.wanted:
            self.reduced_readings += 1
        return self.threads
