"""Make ``import doe`` find the package, not this test folder.

A bare ``pytest`` (as opposed to ``python -m pytest``) does not put the repository root on
``sys.path``, and ``tests/`` is on it (``tests/conftest.py``), so ``tests/doe`` would be taken as
a namespace package called ``doe``. Putting the root first fixes that for this folder.
"""

import sys
from pathlib import Path

ROOT = str(Path(__file__).resolve().parents[2])
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)
if "doe" in sys.modules and getattr(sys.modules["doe"], "__file__", None) is None:
    del sys.modules["doe"]
