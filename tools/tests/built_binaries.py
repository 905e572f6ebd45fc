"""The C++ binaries some Python tests run: ctest passes their paths (PVN3D_CLI,
PVN3D_CONFORMANCE_TESTS); run by hand, the tests look in build/. When a binary is missing the
tests that need it are skipped (ctest never skips them: it sets the variables, and a variable that
names no file fails)."""

import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULTS = {"PVN3D_CLI": os.path.join(ROOT, "build", "pvn3d"),
            "PVN3D_CONFORMANCE_TESTS": os.path.join(ROOT, "build", "tests",
                                                    "pvn3d_conformance_tests")}


def path(variable):
    """The binary's path, or None when it is not built and ctest did not name it."""
    given = os.environ.get(variable)
    p = given or DEFAULTS[variable]
    if not os.path.exists(p):
        if given:
            raise FileNotFoundError(f"{variable}={p} does not exist")
        return None
    return p
