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


def without_timing(obj, keys=("step_time_us", "forecast_time_us", "time_per_scan_us")):
    """`obj` (metrics.json's dict) without its wall times, which differ run to run."""
    if isinstance(obj, dict):
        return {k: without_timing(v, keys) for k, v in obj.items() if k not in keys}
    if isinstance(obj, list):
        return [without_timing(v, keys) for v in obj]
    return obj
