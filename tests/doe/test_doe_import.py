import subprocess
import sys


def test_import_doe_pulls_in_no_service_package():
    code = (
        "import sys, doe\n"
        "bad = sorted({m.split('.')[0] for m in sys.modules} & {'fastapi', 'sqlalchemy', 'celery',"
        " 'redis', 'pydantic', 'starlette', 'uvicorn', 'numba', 'solver', 'db', 'api', 'worker'})\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
