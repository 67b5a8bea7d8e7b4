"""Runs pytest on dempc's Python tests; exits 77 (ctest: skipped) naming what is missing when
numpy or pytest is not installed."""
import sys

missing = []
for name in ("numpy", "pytest"):
    try:
        __import__(name)
    except ImportError:
        missing.append("python3-" + name)
if missing:
    print("Python tests skipped: %s not installed (Debian 12: apt-get install %s, or bash "
          ".ci/install)" % (", ".join(missing), " ".join(missing)))
    sys.exit(77)
import pytest

sys.exit(pytest.main(["-q", "-p", "no:cacheprovider"] + sys.argv[1:]))
