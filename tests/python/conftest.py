import os

import pytest


def pytest_addoption(parser):
    parser.addoption("--fj-sim", required=True)
    parser.addoption("--fj-dynamics", required=True)
    parser.addoption("--fj-sweep", required=True)
    parser.addoption("--work", required=True)


@pytest.fixture(scope="session")
def tools(request):
    work = request.config.getoption("--work")
    os.makedirs(work, exist_ok=True)
    return {k: request.config.getoption("--" + k.replace("_", "-")) for k in ("fj_sim", "fj_dynamics", "fj_sweep", "work")}


@pytest.fixture(scope="session")
def source_dir():
    return os.environ.get("FJ_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
