"""pytest set-up: real YADE (Debian's yade-double Python package) and the gcd package from the build tree.

Run through ctest, or by hand:
    OMP_NUM_THREADS=1 PYTHONPATH=build/py:/usr/lib/x86_64-linux-gnu/yade-double/py /usr/bin/python3 -m pytest tests/python
"""
import os
import sys

YADE_PY = "/usr/lib/x86_64-linux-gnu/yade-double/py"
if YADE_PY not in sys.path:
    sys.path.append(YADE_PY)
os.environ.setdefault("OMP_NUM_THREADS", "1")

import pytest  # noqa: E402
import yade  # noqa: E402,F401


@pytest.fixture
def O():
    omega = yade.wrapper.Omega()
    omega.reset()
    yield omega
    omega.reset()
