import numpy as np
import pytest

import ikswitch


@pytest.fixture(scope="session")
def vs060():
    return ikswitch.Arm(ikswitch.urdf_path("denso_vs060"), "base_link", "tcp")


@pytest.fixture(scope="session")
def cell():
    return ikswitch.Workcell(object="lshape")


@pytest.fixture
def rng():
    return np.random.default_rng(1234)
