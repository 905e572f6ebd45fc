"""The C++ configurations and weight lists (tests/tools/config_dump.cpp), when it is built.

ctest passes its path in PVN3D_CONFIG_DUMP; run by hand, the tests look in build/tests/. If it is
missing, the tests that need it are skipped (ctest never skips them: it sets the variable).
"""

import functools
import json
import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def executable():
    path = os.environ.get("PVN3D_CONFIG_DUMP") or os.path.join(ROOT, "build", "tests",
                                                               "pvn3d_config_dump")
    if not os.path.exists(path):
        if os.environ.get("PVN3D_CONFIG_DUMP"):
            raise FileNotFoundError(f"PVN3D_CONFIG_DUMP={path} does not exist")
        return None
    return path


@functools.lru_cache(maxsize=1)
def load():
    """{"configs": {name: to_json()}, "weights": {name: [{key, shape, used}]}} or None."""
    if executable() is None:
        return None
    out = subprocess.run([executable()], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def parse(config_json):
    """NetworkConfig::from_json(config_json).to_json(), as a dict; ValueError with C++'s message
    if C++ refuses it."""
    r = subprocess.run([executable(), "--parse"], input=config_json, capture_output=True,
                       text=True)
    if r.returncode != 0:
        raise ValueError(r.stderr.strip())
    return json.loads(r.stdout)
