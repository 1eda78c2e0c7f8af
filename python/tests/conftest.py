import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "scenarios" / "shipped"


@pytest.fixture
def shipped():
    return SHIPPED


@pytest.fixture
def chaostrack_bin():
    """The CLI of the same build (CHAOSTRACK_BIN, set by ctest)."""
    path = os.environ.get("CHAOSTRACK_BIN")
    if not path:
        pytest.skip("CHAOSTRACK_BIN is not set")
    return path
