"""Transparency metrics (Definitions 2–5, Eq. 67) against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.analysis.metrics import transparency, windowed_mean_square


def test_windowed_mean_square_of_a_sine_is_half_the_amplitude_squared():
    t = np.linspace(0.0, 10.0, 100001)
    starts, ms = windowed_mean_square(t, 3.0 * np.sin(2 * np.pi * t), 1.0)  # whole periods per window
    assert len(starts) == 10
    np.testing.assert_allclose(ms, 4.5, rtol=1e-8)


def test_windowed_mean_square_of_a_decaying_exponential():
    t = np.linspace(0.0, 4.0, 40001)
    _starts, ms = windowed_mean_square(t, np.exp(-t), 2.0)
    expected = [(np.exp(-2 * a) - np.exp(-2 * (a + 2))) / 2 / 2 for a in (0.0, 2.0)]
    np.testing.assert_allclose(ms, expected, rtol=1e-7)


def test_transparency_summary():
    t = np.linspace(0.0, 5.0, 5001)
    v_m = np.sin(t)
    v_s = v_m + 0.1 * np.exp(-2 * t)
    res = transparency(t, F_h=np.cos(t), F_e=np.cos(t) + 1e-9, v_m=v_m, v_s=v_s, window=1.0)
    assert res.max_force_error == pytest.approx(1e-9, rel=1e-6)
    assert res.max_velocity_error_first == pytest.approx(0.1)
    assert res.max_velocity_error_last == pytest.approx(0.1 * np.exp(-8.002), rel=1e-6)  # first sample after t = 4
    assert res.velocity_error_ratio < 1e-3
    assert np.all(np.diff(res.mean_square_velocity_error) < 0)


def test_bad_window():
    with pytest.raises(ValueError):
        windowed_mean_square(np.array([0.0, 1.0]), np.array([1.0, 1.0]), 0.0)
