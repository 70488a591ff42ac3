"""Bounded HTTP load on a running Kerf: status reads, analyses and observation writes.

    python bench/load.py                       # starts its own `kerf serve` (embedded), 50 x 60 s
    python bench/load.py --clients 10 --duration 10 --json
    python bench/load.py --url http://127.0.0.1:8000 --token kerf_...   # an existing server

It is a separate process from the server and talks to it over loopback only (a non-loopback
``--url`` is refused). It stops by itself: after ``--duration`` seconds or ``--max-requests``
requests, whichever comes first. Without ``--url`` it starts ``kerf serve`` (with its
supervised worker; the inherited ``KERF_*`` settings choose SQLite or PostgreSQL + Redis) in a
temporary data directory, seeds a measured L9 study with observations and launches a simulated
L4 study so that workers run while the load is on. Each client loops over three requests:

- ``GET /api/v1/studies/{id}`` (status of the running simulated study),
- ``GET /api/v1/studies/{id}/analysis?pool=D`` (ANOVA of the measured study),
- ``PUT /api/v1/studies/{id}/runs/{n}/observations`` (a measured value, replicates 1..2).

It prints p50 / p99 latency and the error rate per kind (any status other than 200, or a
transport error, counts as an error). A benchmark: it prints figures, it never fails on time.
"""

from __future__ import annotations

import argparse
import asyncio
import ipaddress
import json
import os
import random
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from urllib.parse import urlparse

import httpx

from doe.datasets import YANG_EL_HAIK_PULL_OFF

REPO_ROOT = Path(__file__).resolve().parent.parent
HARD_MAX_CLIENTS = 200
HARD_MAX_DURATION_S = 600.0
HARD_MAX_REQUESTS = 200_000

PULL_OFF = [list(run) for run in YANG_EL_HAIK_PULL_OFF]  # taguchi.md §6

MEASURED = {
    "name": "load: pull-off force",
    "array": "L9",
    "factors": [{"name": n, "levels": [1, 2, 3], "column": i + 1} for i, n in enumerate("ABCD")],
    "response": {"output": "pull_off_force_n", "characteristic": "larger_is_better"},
    "mode": "measured",
    "replicates": 2,
}
SIMULATED = {
    "name": "load: simulated L4",
    "array": "L4",
    "mode": "simulated",
    "factors": [
        {"name": "A", "parameter": "tool.rake_deg", "levels": [0.0, 10.0]},
        {"name": "B", "parameter": "friction", "levels": [0.2, 0.4]},
        {"name": "C", "parameter": "cut.speed_m_min", "levels": [2500.0, 3000.0]},
    ],
    "response": {"output": "forces.fc_n_per_mm", "characteristic": "smaller_is_better"},
    "scene": {
        "resolution": {"particles_per_chip": 4},
        "cut": {"length_mm": 0.3, "uncut_chip_thickness_mm": 0.2, "speed_m_min": 3000.0},
    },
}


def loopback_url(url: str) -> str:
    host = urlparse(url).hostname or ""
    try:
        ok = host == "localhost" or ipaddress.ip_address(host).is_loopback
    except ValueError:
        ok = False
    if not ok:
        raise SystemExit(f"load.py: {url} is not a loopback address; this tool never leaves it")
    return url.rstrip("/")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_server(data_dir: Path, port: int) -> subprocess.Popen:
    env = dict(os.environ)
    env.setdefault("KERF_DATA_DIR", str(data_dir))
    env["KERF_TOKEN_REQUIRED"] = "false"
    env["PYTHONPATH"] = str(REPO_ROOT)
    env.setdefault("NUMBA_NUM_THREADS", "1")
    kerf = Path(sys.executable).parent / "kerf"
    log = open(data_dir / "serve.log", "ab")  # noqa: SIM115
    server = subprocess.Popen(
        [str(kerf), "serve", "--host", "127.0.0.1", "--port", str(port), "--log-level", "warning"],
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline:
        if server.poll() is not None:
            raise SystemExit(f"kerf serve exited: see {data_dir / 'serve.log'}")
        try:
            if httpx.get(f"http://127.0.0.1:{port}/health", timeout=5).status_code == 200:
                return server
        except httpx.HTTPError:
            pass
        time.sleep(0.5)
    server.terminate()
    raise SystemExit("kerf serve did not become healthy in 180 s")


def seed(base: str, headers: dict[str, str]) -> tuple[int, int]:
    """A measured L9 with all its observations and a launched simulated L4: (measured, simulated)."""
    with httpx.Client(base_url=base, headers=headers, timeout=120) as client:
        measured = client.post("/api/v1/studies", json=MEASURED)
        measured.raise_for_status()
        measured_id = measured.json()["id"]
        for number, values in enumerate(PULL_OFF, start=1):
            client.put(
                f"/api/v1/studies/{measured_id}/runs/{number}/observations",
                json={"values": values},
            ).raise_for_status()
        simulated = client.post("/api/v1/studies", json=SIMULATED)
        simulated.raise_for_status()
        simulated_id = simulated.json()["id"]
        client.post(f"/api/v1/studies/{simulated_id}/launch").raise_for_status()
    return measured_id, simulated_id


async def client_loop(
    client: httpx.AsyncClient,
    measured_id: int,
    simulated_id: int,
    stop_at: float,
    budget: list[int],
    samples: dict[str, list[float]],
    errors: dict[str, list[str]],
    rng: random.Random,
) -> None:
    kinds = ("status", "analysis", "observation")
    i = rng.randrange(3)
    while time.monotonic() < stop_at and budget[0] > 0:
        budget[0] -= 1
        kind = kinds[i % 3]
        i += 1
        t0 = time.perf_counter()
        try:
            if kind == "status":
                response = await client.get(f"/api/v1/studies/{simulated_id}")
            elif kind == "analysis":
                response = await client.get(f"/api/v1/studies/{measured_id}/analysis?pool=D")
            else:
                number = rng.randint(1, 9)
                values = [round(v + rng.uniform(-0.5, 0.5), 3) for v in PULL_OFF[number - 1]]
                response = await client.put(
                    f"/api/v1/studies/{measured_id}/runs/{number}/observations",
                    json={"values": values, "by": "load.py"},
                )
            elapsed = time.perf_counter() - t0
            if response.status_code != 200:
                errors[kind].append(f"HTTP {response.status_code}: {response.text[:200]}")
            samples[kind].append(elapsed)
        except httpx.HTTPError as exc:
            samples[kind].append(time.perf_counter() - t0)
            errors[kind].append(f"{type(exc).__name__}: {exc}")


def percentile(values: list[float], q: float) -> float | None:
    if not values:
        return None
    ordered = sorted(values)
    k = min(len(ordered) - 1, max(0, round(q / 100.0 * (len(ordered) - 1))))
    return ordered[k]


async def run_load(
    base: str,
    headers: dict[str, str],
    measured_id: int,
    simulated_id: int,
    clients: int,
    duration_s: float,
    max_requests: int,
    timeout_s: float,
) -> dict:
    samples: dict[str, list[float]] = {"status": [], "analysis": [], "observation": []}
    errors: dict[str, list[str]] = {k: [] for k in samples}
    budget = [max_requests]
    limits = httpx.Limits(max_connections=clients, max_keepalive_connections=clients)
    start = time.monotonic()
    async with httpx.AsyncClient(
        base_url=base, headers=headers, timeout=timeout_s, limits=limits
    ) as client:
        await asyncio.gather(
            *(
                client_loop(
                    client,
                    measured_id,
                    simulated_id,
                    start + duration_s,
                    budget,
                    samples,
                    errors,
                    random.Random(seed),
                )  # fmt: skip
                for seed in range(clients)
            )
        )
    wall = time.monotonic() - start
    report: dict = {"clients": clients, "duration_s": round(wall, 1), "kinds": {}}
    total = total_errors = 0
    for kind, values in samples.items():
        total += len(values)
        total_errors += len(errors[kind])
        report["kinds"][kind] = {
            "requests": len(values),
            "errors": len(errors[kind]),
            "error_rate": (len(errors[kind]) / len(values)) if values else None,
            "p50_ms": None if not values else round(1000 * statistics.median(values), 1),
            "p99_ms": None if not values else round(1000 * percentile(values, 99), 1),
            "first_errors": errors[kind][:3],
        }
    every = [v for values in samples.values() for v in values]
    report.update(
        requests=total,
        errors=total_errors,
        error_rate=(total_errors / total) if total else None,
        requests_per_s=round(total / wall, 1) if wall else None,
        p50_ms=None if not every else round(1000 * statistics.median(every), 1),
        p99_ms=None if not every else round(1000 * percentile(every, 99), 1),
    )
    return report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--url", help="an existing server on loopback (default: start one)")
    parser.add_argument("--token", default=os.environ.get("KERF_TOKEN"))
    parser.add_argument("--clients", type=int, default=50)
    parser.add_argument("--duration", type=float, default=60.0, help="seconds of load")
    parser.add_argument("--max-requests", type=int, default=100_000)
    parser.add_argument("--timeout", type=float, default=60.0, help="per request, seconds")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    args = parser.parse_args(argv)
    clients = min(max(args.clients, 1), HARD_MAX_CLIENTS)
    duration = min(max(args.duration, 1.0), HARD_MAX_DURATION_S)
    max_requests = min(max(args.max_requests, 1), HARD_MAX_REQUESTS)
    headers = {"Authorization": f"Bearer {args.token}"} if args.token else {}

    server = None
    tmp = None
    try:
        if args.url:
            base = loopback_url(args.url)
        else:
            tmp = tempfile.TemporaryDirectory(prefix="kerf-load-")
            port = free_port()
            server = start_server(Path(tmp.name), port)
            base = f"http://127.0.0.1:{port}"
        measured_id, simulated_id = seed(base, headers)
        report = asyncio.run(
            run_load(
                base,
                headers,
                measured_id,
                simulated_id,
                clients,
                duration,
                max_requests,
                args.timeout,
            )  # fmt: skip
        )
        with httpx.Client(base_url=base, headers=headers, timeout=60) as client:
            body = client.get(f"/api/v1/studies/{simulated_id}").json()
        report["simulated_runs_done_during_load"] = sum(r["status"] == "done" for r in body["runs"])
        report["server"] = "own kerf serve" if server else base
    finally:
        if server is not None:
            server.send_signal(signal.SIGTERM)
            try:
                server.wait(timeout=90)
            except subprocess.TimeoutExpired:
                server.kill()
        if tmp is not None:
            tmp.cleanup()
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(
            f"{report['clients']} clients, {report['duration_s']} s: {report['requests']} "
            f"requests ({report['requests_per_s']}/s), errors {report['errors']} "
            f"({100 * (report['error_rate'] or 0):.2f} %)"
        )
        print(f"{'kind':<12} {'requests':>9} {'errors':>7} {'p50 ms':>9} {'p99 ms':>9}")
        for kind, k in report["kinds"].items():
            print(
                f"{kind:<12} {k['requests']:>9} {k['errors']:>7} {k['p50_ms']!s:>9} {k['p99_ms']!s:>9}"
            )
        print(
            f"{'all':<12} {report['requests']:>9} {report['errors']:>7} {report['p50_ms']!s:>9} {report['p99_ms']!s:>9}"
        )
        print(f"simulated runs done while loaded: {report['simulated_runs_done_during_load']}/4")
    return 0


if __name__ == "__main__":
    sys.exit(main())
