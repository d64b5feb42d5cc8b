import pytest

import gearmbs as gm


@pytest.fixture
def contact_params():
    """Teeth always in contact: the mean load exceeds the linear amplitude (about 0.67)."""
    return gm.DimensionlessParams(zeta=0.05, Omega=0.85, F0=3.0, b=1.0, error=[(0.2, 0.0)])
