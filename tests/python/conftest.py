import signal

import numpy as np
import pytest

import ikswitch


@pytest.fixture(scope="session", autouse=True)
def sigint_raises_keyboard_interrupt():
    """A shell starts background jobs with SIGINT ignored, and Python then leaves it
    ignored: no Ctrl-C, no KeyboardInterrupt, not even from _thread.interrupt_main.
    The interruption tests need Python's own handler, whatever started pytest."""
    previous = signal.getsignal(signal.SIGINT)
    if previous is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    if previous is signal.SIG_IGN:
        signal.signal(signal.SIGINT, previous)


@pytest.fixture(scope="session")
def vs060():
    return ikswitch.Arm(ikswitch.urdf_path("denso_vs060"), "base_link", "tcp")


@pytest.fixture(scope="session")
def cell():
    return ikswitch.Workcell(object="lshape")


@pytest.fixture
def rng():
    return np.random.default_rng(1234)
