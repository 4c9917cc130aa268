"""The paper's Table 1, reproduced through the env, and what differs in the other settings."""

from __future__ import annotations

import math

import numpy as np
import pytest

from prismatic_arm import benchmark as bm
from prismatic_arm.scenario import PAPER_START, PAPER_TARGET
from prismatic_arm.variants import PAPER_I_C3

PAPER_H = bm.PAPER_HORIZON_S
LONG_H = bm.LONG_HORIZON_S


@pytest.fixture(scope="module")
def paper_cells() -> list[bm.Table1Cell]:
    return bm.run_table1([bm.PAPER], horizons=(PAPER_H, LONG_H))


def _get(cells: list[bm.Table1Cell], horizon: float, ic3: float) -> bm.Table1Cell:
    (c,) = [c for c in cells if c.horizon_s == horizon and c.I_C3 == ic3]
    return c


@pytest.mark.parametrize("k", range(4))
def test_every_cell_is_within_the_printed_digits(paper_cells: list, k: int) -> None:
    c = _get(paper_cells, PAPER_H, PAPER_I_C3[k])
    assert not c.episode.terminated
    # The paper's manoeuvre (the ids draw start and target unless given PAPER_MANOEUVRE).
    np.testing.assert_array_equal(c.episode.q[0], PAPER_START)
    np.testing.assert_array_equal(c.episode.errors[0], np.subtract(PAPER_START, PAPER_TARGET))
    # Printed with d decimals means: truncated to d decimals it is the printed number.
    assert bm.matches_printed(c.e2max, bm.PAPER_E2MAX[k]), c.e2max
    assert bm.matches_printed(c.ts2, bm.PAPER_TS2[k]), c.ts2
    # The settling time lies on the 0.01 s output grid and equals the printed value.
    assert c.ts2 == pytest.approx(float(bm.PAPER_TS2[k]), abs=1e-9)


def test_measured_values_to_four_digits(paper_cells: list) -> None:
    # Measured (READING-NOTES.md): 0.0000 / 0.0207 / 0.0492 / 0.0689; the paper truncates the
    # last to 0.068, rounding would print 0.069.
    e2 = [_get(paper_cells, PAPER_H, ic3).e2max for ic3 in PAPER_I_C3]
    assert e2 == pytest.approx([0.0, 0.0207, 0.0492, 0.0689], abs=5e-5)
    assert round(e2[3], 3) == 0.069 and bm.truncate(e2[3], 3) == 0.068


def test_the_last_cell_depends_on_the_horizon(paper_cells: list) -> None:
    short = [_get(paper_cells, PAPER_H, ic3) for ic3 in PAPER_I_C3]
    long = [_get(paper_cells, LONG_H, ic3) for ic3 in PAPER_I_C3]
    for a, b in zip(short[:3], long[:3], strict=True):
        assert a.ts2 == b.ts2 and a.e2max == b.e2max
    assert short[3].ts2 == pytest.approx(15.34, abs=1e-9)
    assert long[3].ts2 == pytest.approx(18.45, abs=1e-9)  # |e2| re-exits the band near 17.5 s
    # Any run ending before ~16.7 s gives 15.34; between, it grows; a long one is 18.45.
    e = long[3].episode.errors[:, 1]
    outside = [i for i in range(len(e)) if abs(e[i]) >= 1e-3]
    assert 17.0 < outside[-1] * bm.DT < 18.45 and outside[-2] * bm.DT > 17.0
    assert max(abs(x) for x in e[1534:1671]) < 1e-3  # inside the band from 15.34 to 16.7 s


def test_the_long_horizon_is_long_enough() -> None:
    # Nothing re-exits the band after the long horizon: a 200 s run settles at the same times.
    for setting in (bm.PAPER, bm.SETTINGS_BY_KEY["chain-sampled"]):
        a = bm.run_setting(setting, 0.15, LONG_H, record=False)
        b = bm.run_setting(setting, 0.15, 200.0, record=False)
        assert list(a.settling_time) == list(b.settling_time), setting.key
        assert max(a.settling_time) < LONG_H / 2


def test_matches_printed_reads_the_printed_digits() -> None:
    assert bm.matches_printed(0.0689, "0.068") and not bm.matches_printed(0.0679, "0.068")
    assert not bm.matches_printed(0.069, "0.068")
    assert bm.matches_printed(0.0207, "0.02") and not bm.matches_printed(0.0307, "0.02")
    assert bm.matches_printed(4.83, "4.83") and not bm.matches_printed(4.84, "4.83")
    assert bm.matches_printed(12.66 + 1e-13, "12.66") and not bm.matches_printed(12.65, "12.66")
    assert bm.matches_printed(0.0, "≈0") and bm.matches_printed(4e-4, "≈0")
    assert not bm.matches_printed(6e-4, "≈0") and not bm.matches_printed(math.inf, "4.83")


def test_the_friction_pair_cancels_in_continuous_time(paper_cells: list) -> None:
    # With the law in the loop, +mu N sign(dq3) cancels -mu N sign(dq3): friction "none" with the
    # exact law (which in the paper reading has the printed gravity terms) gives the same table.
    frictionless = bm.SETTINGS_BY_KEY["paper-frictionless"]
    for ic3 in PAPER_I_C3:
        ep = bm.run_setting(frictionless, ic3, PAPER_H, record=False)
        c = _get(paper_cells, PAPER_H, ic3)
        assert ep.overshoot[1] == pytest.approx(c.e2max, abs=1e-12)
        assert ep.settling_time[1] == c.ts2


def test_sampling_shifts_the_numbers_and_breaks_the_printed_friction_compensation(
    paper_cells: list,
) -> None:
    # Held over 0.01 s, the efforts of the same law overshoot by several percent more
    # (0.0221 instead of 0.0207 at I_C3 = 0.05).
    sampled = bm.SETTINGS_BY_KEY["paper-frictionless-sampled"]
    for ic3 in PAPER_I_C3[1:]:
        ep = bm.run_setting(sampled, ic3, PAPER_H, record=False)
        cont = _get(paper_cells, PAPER_H, ic3).e2max
        assert 1.03 * cont < ep.overshoot[1] < 1.10 * cont, (ic3, ep.overshoot[1], cont)
    # With the paper's friction, the held compensation no longer cancels it inside the step:
    # the slider is driven out of its travel within about a second.
    ep = bm.run_setting(bm.SETTINGS_BY_KEY["paper-sampled"], 0.05, PAPER_H, record=False)
    assert ep.terminated and ep.termination == "out_of_travel" and ep.length * bm.DT < 1.5


def test_the_chain_model_is_slower_and_overshoots_more(paper_cells: list) -> None:
    chain = bm.SETTINGS_BY_KEY["chain"]
    for ic3 in PAPER_I_C3[1:]:
        ep = bm.run_setting(chain, ic3, LONG_H, record=False)
        paper = _get(paper_cells, LONG_H, ic3)
        assert ep.success
        assert ep.overshoot[1] > 1.05 * paper.e2max
        assert ep.settling_time[1] > paper.ts2
    # Measured once and pinned against drift: e2max 0.0295, ts2 19.15 s at I_C3 = 0.05, 0.15.
    assert bm.run_setting(chain, 0.05, LONG_H, record=False).overshoot[1] == pytest.approx(
        0.0295, abs=5e-5
    )
    assert bm.run_setting(chain, 0.15, LONG_H, record=False).settling_time[1] == pytest.approx(
        19.15, abs=1e-9
    )
