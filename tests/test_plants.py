import numpy as np
import pytest
from scipy import signal

from ilc_gym import plants


def test_tt3000_poles_and_dc_gain_match_eq_12():
    g = plants.tt3000()
    assert g.dt == 0.01
    np.testing.assert_allclose(np.sort(np.roots(g.den)), [0.7583, 0.9007], atol=1e-4)
    assert plants.to_discrete(g).dc_gain == pytest.approx(0.02277 / (1 - 1.659 + 0.683))


def test_crs465_joint5_is_non_minimum_phase_with_eq_21_dc_gain():
    g = plants.crs465(5)
    np.testing.assert_allclose(np.roots(g.num), [564.5 / 0.5967])
    assert np.polyval(g.num, 0) / np.polyval(g.den, 0) == pytest.approx(564.5 / 603.5)
    assert np.all(np.real(np.roots(g.den)) < 0)


@pytest.mark.parametrize("joint", [0, 7, 2.0, "5", True])
def test_crs465_rejects_bad_joint(joint):
    with pytest.raises(ValueError, match=r"joint must be an integer 1\.\.6"):
        plants.crs465(joint)


@pytest.mark.filterwarnings("ignore::scipy.signal.BadCoefficients")
@pytest.mark.parametrize("joint", range(1, 7))
def test_zoh_discretization_matches_scipy_dlsim(joint):
    rng = np.random.default_rng(joint)
    u = rng.normal(size=300)
    ours = plants.to_discrete(plants.crs465(joint), 0.001).simulate(u)
    reference = signal.cont2discrete(
        (plants.crs465(joint).num, plants.crs465(joint).den), 0.001, method="zoh"
    )
    _, y = signal.dlsim((np.squeeze(reference[0]), reference[1], 0.001), u)
    np.testing.assert_allclose(ours, y[:, 0], rtol=1e-9, atol=1e-12)


def test_simulate_is_exactly_dlsim_without_hidden_shift():
    u = np.random.default_rng(0).normal(size=200)
    _, y = signal.dlsim(plants.tt3000(), u)
    out = plants.to_discrete(plants.tt3000()).simulate(u)
    np.testing.assert_allclose(out, y[:, 0], rtol=1e-12, atol=1e-14)
    assert out[0] == 0.0  # relative degree 1: the first sample cannot see the input


def test_markov_matrix_times_input_equals_simulation():
    u = np.random.default_rng(1).normal(size=50)
    g = plants.markov_matrix(plants.tt3000(), 50)
    np.testing.assert_allclose(g @ u, plants.to_discrete(plants.tt3000()).simulate(u), atol=1e-13)
    assert np.allclose(np.triu(g, 1), 0.0)


def test_python_control_models_are_accepted():
    control = pytest.importorskip("control")
    sys_c = control.tf([564.5], [1.0, 61.34, 603.5])
    sys_d = control.ss(control.tf([0.02277, 0.0], [1.0, -1.659, 0.683], 0.01))
    u = np.random.default_rng(2).normal(size=100)
    a = plants.to_discrete(sys_c, 0.001).simulate(u)
    b = plants.to_discrete(signal.lti([564.5], [1.0, 61.34, 603.5]), 0.001).simulate(u)
    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(
        plants.to_discrete(sys_d).simulate(u),
        plants.to_discrete(plants.tt3000()).simulate(u),
        atol=1e-12,
    )


def test_frequency_response_continuous_and_discrete():
    f = np.array([0.0, 1.0, 10.0])
    s = 2j * np.pi * f
    np.testing.assert_allclose(
        plants.frequency_response(plants.crs465(5), f),
        (-0.5967 * s + 564.5) / (s**2 + 61.34 * s + 603.5),
    )
    z = np.exp(2j * np.pi * f * 0.01)
    np.testing.assert_allclose(
        plants.frequency_response(plants.tt3000(), f), 0.02277 * z / (z**2 - 1.659 * z + 0.683)
    )


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: plants.named_plant("tt300"), "unknown plant 'tt300'; known plants: crs465-j1"),
        (lambda: plants.as_scipy([1, 2]), "plant must be a plant name, a scipy.signal"),
        (lambda: plants.as_scipy(signal.lti([1, 2, 3], [1, 2])), "plant must be proper"),
        (lambda: plants.to_discrete(plants.crs465(1)), "a continuous plant needs dt"),
        (lambda: plants.to_discrete(plants.tt3000(), 0.001), "discrete plant has dt=0.01 s"),
        (lambda: plants.to_discrete(signal.lti([1], [1, np.nan]), 0.1), "must be finite"),
        (
            lambda: plants.as_scipy(
                signal.StateSpace(np.eye(2), np.eye(2), np.eye(2), np.zeros((2, 2)))
            ),
            "plant must be SISO",
        ),
        (lambda: plants.markov_matrix(plants.tt3000(), 0), "p must be a positive integer"),
    ],
)
def test_bad_models_get_clear_errors(call, message):
    with pytest.raises((ValueError, TypeError), match=message):
        call()
