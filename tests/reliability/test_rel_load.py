"""The bounded load test in `make test`: bench/load.py (a second process, its own `kerf serve`)
with 20 clients for 15 s on status, analysis and observation writes while a worker runs:
zero errors. The 50-client, 60 s figures are in docs/performance.md."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from reliability_helpers import REPO_ROOT, kerf_env

pytestmark = [pytest.mark.slow]


def test_load_has_no_errors(tmp_path) -> None:
    env = kerf_env(data_dir=tmp_path / "data")
    done = subprocess.run(
        [sys.executable, str(REPO_ROOT / "bench" / "load.py"), "--clients", "20",
         "--duration", "15", "--json"],
        env=env, capture_output=True, text=True, timeout=420,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    report = json.loads(done.stdout)
    assert report["requests"] > 20, report
    assert report["errors"] == 0, json.dumps(report["kinds"], indent=1)
    for kind in ("status", "analysis", "observation"):
        assert report["kinds"][kind]["requests"] > 0, report
