import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_import_doe_pulls_in_no_service_package():
    # architecture.md: doe works alone; scipy.stats and pandas load only when used
    code = (
        "import sys, doe\n"
        "bad = sorted({m.split('.')[0] for m in sys.modules} & {'fastapi', 'sqlalchemy', 'celery',"
        " 'redis', 'pydantic', 'starlette', 'uvicorn', 'numba', 'solver', 'db', 'api', 'worker',"
        " 'statsmodels'})\n"
        "bad += [m for m in ('scipy.stats', 'pandas') if m in sys.modules]\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT
    )
    assert out.stdout.strip() == ""
