# Shared fixtures of the Python tests: the repository, the dempc program and a small packing.
# ctest sets DEMPC_SOURCE_DIR, DEMPC_CLI (the program, if built) and XDG_CACHE_HOME (a run
# cache inside the build tree, so the tests never touch the user's).
import os
import pathlib

import pytest

import dempc

SOURCE = pathlib.Path(os.environ.get("DEMPC_SOURCE_DIR", pathlib.Path(__file__).parents[2]))


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("DEMPC_CLI", "")
    if not path or not os.path.exists(path):
        pytest.skip("the dempc program is not built (DEM_BUILD_APPS=OFF): nothing to compare with")
    return path


@pytest.fixture(scope="session")
def small_packing_file(tmp_path_factory):
    """A 1000-sphere packing saved to a file (the evaluations' packing)."""
    path = tmp_path_factory.mktemp("packing") / "p1000.json"
    dempc.Packing.generate(1000, seed=3).save(path)
    return path


@pytest.fixture(scope="session")
def surrogate_file():
    return SOURCE / "data" / "calibrations" / "surrogates" / "c974f6ae04547e3a.json"
