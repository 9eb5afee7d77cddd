import re

import numpy as np
import pytest

from ilc_gym import dsp

DT, P = 0.001, 1000  # 1 Hz bins


def _tone(f_hz, phase=0.0):
    return np.cos(2 * np.pi * f_hz * np.arange(P) * DT + phase)


def test_ideal_cutoff_keeps_the_bins_up_to_the_cutoff_and_removes_the_rest():
    x = 0.3 + _tone(3) + 0.5 * _tone(10, 0.4) + 0.2 * _tone(11) + 0.1 * _tone(40)
    y = dsp.dft_lowpass(x, 10.0, DT)
    np.testing.assert_allclose(y, 0.3 + _tone(3) + 0.5 * _tone(10, 0.4), atol=1e-12)
    np.testing.assert_allclose(dsp.dft_lowpass(x, 500.0, DT), x, atol=1e-12)


def test_per_column_cutoffs_and_no_end_extension():
    x = np.column_stack([_tone(2) + _tone(30), _tone(2) + _tone(30)])
    y = dsp.dft_lowpass(x, np.array([5.0, 50.0]), DT)
    np.testing.assert_allclose(y[:, 0], _tone(2), atol=1e-12)
    np.testing.assert_allclose(y[:, 1], x[:, 1], atol=1e-12)
    # a ramp is treated as one period of a sawtooth (circular, no extension): the cutoff rings
    ramp = np.arange(P) * DT
    assert abs(dsp.dft_lowpass(ramp, 5.0, DT)[0] - 0.5) < 0.1


def test_response_shapes_and_values():
    f = np.array([0.0, 4.9, 5.0, 5.1, 100.0])
    np.testing.assert_array_equal(dsp.dft_lowpass_response(f, 5.0), [1, 1, 1, 0, 0])
    r = dsp.dft_lowpass_response(f, [5.0, 200.0])
    assert r.shape == (5, 2)
    np.testing.assert_array_equal(r[:, 1], 1)


def test_dft_filter_applies_a_per_bin_response():
    f = dsp.dft_frequencies(P, DT)
    quarter_lag = np.exp(-1j * np.pi / 2) * np.ones(f.size)
    quarter_lag[0] = 1.0
    y = dsp.dft_filter(_tone(7), quarter_lag)
    np.testing.assert_allclose(y, _tone(7, -np.pi / 2), atol=1e-12)
    message = "response must have 501 bins for a 1000-sample trial, got 3"
    with pytest.raises(ValueError, match=re.escape(message)):
        dsp.dft_filter(_tone(7), np.ones(3))


@pytest.mark.parametrize("p", [100, 101])
def test_bin_energy_sums_to_the_signal_energy_and_locates_a_sinusoid(p):
    dt = 0.01
    rng = np.random.default_rng(p)
    x = rng.normal(size=(p, 2))
    freqs, energy = dsp.dft_bin_energy(x, dt)
    assert energy.shape == freqs.shape == (p // 2 + 1,)
    assert energy.sum() == pytest.approx(np.sum(x**2) * dt, rel=1e-12)  # Parseval
    t = np.arange(p) * dt
    tone = 0.3 * np.sin(2 * np.pi * 20.0 * t)  # 20 Hz is bin 20 (p = 100) / near it (p = 101)
    freqs, energy = dsp.dft_bin_energy(tone, dt)
    assert freqs[np.argmax(energy)] == pytest.approx(20.0, abs=0.5)
    assert energy.sum() == pytest.approx(np.sum(tone**2) * dt, rel=1e-12)
