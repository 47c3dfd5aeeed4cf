"""Shared helpers for the sim_plant tests."""
from __future__ import annotations


import pytest

from sim_plant.params import FrictionParams, SensorParams, default_params  # noqa: E402


def ideal_params(machine: str, **kw):
    """crane.ini crane, no friction, noiseless unquantised sensors without latency."""
    p = default_params(machine)
    p.friction = FrictionParams(coulomb_coeff=0.0, viscous=0.0)
    p.sensors = {k: SensorParams() for k in p.sensors}
    for k, v in kw.items():
        setattr(p, k, v)
    return p


@pytest.fixture
def bridge():
    return ideal_params("bridge")


@pytest.fixture
def harbour():
    return ideal_params("harbour")
