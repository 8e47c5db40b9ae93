"""Fault rates: parsing and validation."""

import math

import pytest

from iras.errors import InvalidValue
from iras.sim.faults import FaultRates, parse_faults


def test_parse_full_and_partial_specs():
    assert parse_faults("slip=0.1,bump=0.2,jam=0.3") == FaultRates(0.1, 0.2, 0.3)
    assert parse_faults(" jam = 1 , slip=0 ") == FaultRates(slip=0.0, jam=1.0)
    assert parse_faults("") == FaultRates()
    assert parse_faults("none") == FaultRates()
    r = FaultRates(0.25, 0.5, 1.0)
    assert parse_faults(r.as_spec()) == r


@pytest.mark.parametrize(
    "spec",
    [
        "slipp=0.1",
        "slip=0.1,slip=0.2",
        "slip",
        "slip=abc",
        "slip=nan",
        "jam=-0.1",
        "bump=1.5",
        "slip=inf",
    ],
)
def test_parse_rejects_bad_specs(spec):
    with pytest.raises(InvalidValue):
        parse_faults(spec)


@pytest.mark.parametrize("value", [math.nan, -0.01, 1.01, "0.1", True])
def test_rates_validated(value):
    with pytest.raises(InvalidValue):
        FaultRates(slip=value)
