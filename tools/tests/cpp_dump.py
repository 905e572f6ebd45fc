"""The C++ configurations and weight lists (tests/tools/config_dump.cpp), when it is built.

ctest passes its path in PVN3D_CONFIG_DUMP; run by hand, the tests look in build/tests/. If it is
missing, the tests that need it are skipped (ctest never skips them: it sets the variable).
"""

import functools
import json
import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@functools.lru_cache(maxsize=1)
def load():
    path = os.environ.get("PVN3D_CONFIG_DUMP") or os.path.join(ROOT, "build", "tests",
                                                               "pvn3d_config_dump")
    if not os.path.exists(path):
        if os.environ.get("PVN3D_CONFIG_DUMP"):
            raise FileNotFoundError(f"PVN3D_CONFIG_DUMP={path} does not exist")
        return None
    out = subprocess.run([path], check=True, capture_output=True, text=True).stdout
    return json.loads(out)
