"""Fixtures shared by the report tests."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "fixtures"))
import browser  # noqa: E402


@pytest.fixture(scope="session")
def chromium():
    """Path of a headless Chromium (installed with apt if missing); the test skips, saying
    why, only when none can be had."""
    path, why = browser.find_or_install_chromium()
    if path is None:
        pytest.skip(f"no headless browser: {why}")
    return path
