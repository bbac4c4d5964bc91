"""lauv_control.core.authority.disturbance_margin: the bisection's figure against the runs it
bisects, and what limits the PID baseline (its rate integral's clamp i_max)."""
from __future__ import annotations

import math

import pytest

from lauv_control.core.authority import disturbance_margin, holds, saturating_moment
from lauv_control.core.gains import default_heading_gains

pytestmark = pytest.mark.unit


def test_margin_is_the_edge_between_held_and_not_held():
    r = disturbance_margin("smc", "heading", resolution=0.02)
    m_sat = saturating_moment("heading")
    assert r["saturating_moment_n_m"] == pytest.approx(abs(m_sat))
    assert 0.9 <= r["held_fraction"] <= 1.2
    assert holds("smc", "heading", r["held_fraction"] * m_sat)["held"]
    if r["held_fraction"] < 1.2:
        assert not holds("smc", "heading", (r["held_fraction"] + 0.02) * m_sat)["held"]


def test_pid_margin_is_set_by_its_integral_clamp():
    """The PID's rate integral is clamped to i_max of fin: beyond the moment i_max balances
    (plus the proportional share of the standing error allowed) it keeps a standing error."""
    pid = default_heading_gains().pid
    frac_imax = pid.i_max / pid.fin_max
    r = disturbance_margin("pid", "heading", resolution=0.02)
    assert frac_imax - 0.05 <= r["held_fraction"] <= frac_imax + 0.1, (r, frac_imax)
    above = holds("pid", "heading", (r["held_fraction"] + 0.1) * saturating_moment("heading"))
    assert not above["held"] and above["error_deg"] > 0.2
    assert above["fin_deg"] < math.degrees(pid.fin_max) - 0.5      # not the fin: the clamp
