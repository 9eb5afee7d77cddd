"""Wavelet-packet band signals and the distribution index (paper 000 Sec. II, PyWavelets)."""

import numpy as np
import pytest
import pywt
from scipy.signal import chirp

from ilc_gym.dsp import distribution_index, max_packet_level, packet_band_edges, packet_bands

DT = 0.01


@pytest.mark.parametrize("wavelet", ["haar", "db4", "sym5", "coif2"])
@pytest.mark.parametrize("mode", ["symmetric", "periodization", "zero"])
@pytest.mark.parametrize("level", [1, 3, 4])
def test_bands_have_full_length_and_sum_back_to_the_signal(wavelet, mode, level):
    x = np.random.default_rng(level).normal(size=300)
    bands = packet_bands(x, level, wavelet, mode)
    assert bands.shape == (2**level, 300)
    np.testing.assert_allclose(bands.sum(axis=0), x, atol=1e-11)


def test_each_band_is_pywavelets_own_reconstruction_of_one_leaf():
    x = np.random.default_rng(7).normal(size=257)
    tree = pywt.WaveletPacket(x, "db4", mode="symmetric", maxlevel=3)
    leaves = tree.get_level(3, order="freq")
    bands = packet_bands(x, 3, "db4", "symmetric")
    for band, leaf in zip(bands, leaves, strict=True):
        alone = pywt.WaveletPacket(None, "db4", mode="symmetric", maxlevel=3)
        alone[leaf.path] = leaf.data
        np.testing.assert_allclose(band, alone.reconstruct(update=False)[:257], atol=1e-12)


def test_two_dimensional_input_is_decomposed_per_column():
    x = np.random.default_rng(8).normal(size=(200, 3))
    bands = packet_bands(x, 3)
    assert bands.shape == (8, 200, 3)
    for i in range(3):
        np.testing.assert_allclose(bands[:, :, i], packet_bands(x[:, i], 3), atol=1e-13)


@pytest.mark.parametrize("region", range(8))
def test_bands_are_frequency_ordered(region):
    edges = packet_band_edges(3, DT)
    centre = 0.5 * (edges[region] + edges[region + 1])
    t = np.arange(1000) * DT
    x = np.sin(2 * np.pi * centre * t)
    energy = (packet_bands(x, 3, "db8")[:, 100:-100] ** 2).sum(axis=1)
    assert np.argmax(energy) == region


def test_distribution_index_of_a_chirp_rises_with_time():
    t = np.arange(2000) * DT
    x = chirp(t, f0=0.5, t1=t[-1], f1=48.0)
    index = distribution_index(packet_bands(x, 3))
    medians = [np.median(seg) for seg in np.array_split(index, 8)]
    assert medians[0] == 1 and medians[-1] == 8
    assert np.all(np.diff(medians) >= 0)
    assert np.corrcoef(np.arange(2000), index)[0, 1] > 0.9


def test_distribution_index_measures():
    bands = np.array([[1.0, -5.0, 0.0], [2.0, 1.0, 0.0], [-3.0, 0.5, 0.0]])  # 3 regions, 3 samples
    np.testing.assert_array_equal(distribution_index(bands, "abs"), [3, 1, 1])
    np.testing.assert_array_equal(distribution_index(bands, "signed"), [2, 2, 1])


def test_band_edges_span_zero_to_nyquist():
    np.testing.assert_allclose(packet_band_edges(2, DT), [0, 12.5, 25, 37.5, 50])


def test_validation_messages():
    assert max_packet_level(100, "db4") == 3
    with pytest.raises(
        ValueError,
        match=r"level=4 is too deep for p=100 samples with wavelet 'db4' "
        r"\(PyWavelets dwt_max_level: 3\)",
    ):
        packet_bands(np.zeros(100), 4, "db4")
    with pytest.raises(
        ValueError,
        match=r"wavelet must be the name of a discrete PyWavelets wavelet"
        r" .* got 'morl'",
    ):
        packet_bands(np.zeros(100), 2, "morl")
    with pytest.raises(ValueError, match=r"mode must be one of the PyWavelets modes .* got 'edge'"):
        packet_bands(np.zeros(100), 2, "db4", "edge")
    with pytest.raises(ValueError, match=r"level must be a positive integer, got 0"):
        packet_bands(np.zeros(100), 0)
    with pytest.raises(ValueError, match=r"measure must be one of \('abs', 'signed'\), got 'max'"):
        distribution_index(np.zeros((2, 5)), "max")
