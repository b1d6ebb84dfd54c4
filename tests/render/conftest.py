import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))


@pytest.fixture(scope="session")
def pr():
    """The render package with its variant selected (imports mitsuba only after the LLVM choice)."""
    import pipeline.render as render

    render.select_variant()
    return render
