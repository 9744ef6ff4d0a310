"""Shared, expensive objects of the feed-forward tests (built once per worker)."""

import numpy as np
import pytest

from flexdyn.cases.macchelli import macchelli_link, macchelli_reference
from flexdyn.feedforward.discretize import matched
from flexdyn.feedforward.fe_model import timoshenko_fe
from flexdyn.feedforward.link import RotatingLink
from flexdyn.feedforward.timoshenko_modal import link_modes

TS = 0.005


@pytest.fixture(scope="session")
def link():
    """The paper's link, moduli as printed (E = 200e6, G = 75e6)."""
    return macchelli_link(reading="printed")


@pytest.fixture(scope="session")
def stubby():
    """A short thick steel link whose higher modes lie above sqrt(kGA/rhoI) (eq. 21)."""
    return RotatingLink.from_section(length=0.1, E=200e9, G=75e9, density=7800.0, width=0.05,
                                     height=0.05, shear_coefficient=0.85, name="stubby")


@pytest.fixture(scope="session")
def modal(link):
    return link_modes(link=link, n_modes=8)


@pytest.fixture(scope="session")
def fe(link):
    return timoshenko_fe(link=link, n_elements=100)


@pytest.fixture(scope="session")
def paper_gd(modal):
    """Matched G_d of G~ (N_m = 4, eq. 25 as printed) at Ts = 0.005 s."""
    mm = modal.modal_model(n_modes=4, form="paper")
    return matched(mm.statespace(), dt=TS, zeros=mm.zeros(), poles=mm.poles())


@pytest.fixture(scope="session")
def reference(link):
    return macchelli_reference()


@pytest.fixture(scope="session")
def paper_study():
    """The paper's case as in examples/macchelli_link.yaml (smaller convergence table)."""
    from flexdyn.cases.macchelli import PAPER_PD, macchelli_settings
    from flexdyn.feedforward.study import run_study

    # the paper's tip PD only (the example adds the hub PD, whose stable-gain search on the
    # 100-element FE plant costs about 20 s)
    return run_study(settings=macchelli_settings(
        reading="printed", methods=("steering", "steering_zoh", "stable_inversion", "dcp",
                                    "zpetc", "feedback"), convergence_modes=(2, 4, 8),
        loops=(PAPER_PD,)))
