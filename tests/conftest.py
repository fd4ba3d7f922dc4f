from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
THIRDPARTY = SHARED / "thirdparty"


@pytest.fixture
def rng():
    return np.random.default_rng(0)


@pytest.fixture(scope="session")
def thirdparty() -> Path:
    if not THIRDPARTY.exists():
        pytest.skip(f"{THIRDPARTY} not present (CI lays ../shared beside the clone)")
    return THIRDPARTY
