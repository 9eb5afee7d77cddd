import numpy as np
import pytest
from scipy import optimize, signal

from ilc_gym import analysis, plants


def _brute_force_band(gain, lead, dt=0.01):
    """First frequency where |1 − γ z^l G| ≥ 1 for eq. 12, from the printed coefficients."""
    f = np.linspace(1e-4, 50.0, 500001)
    z = np.exp(2j * np.pi * f * dt)
    g = 0.02277 * z / (z**2 - 1.659 * z + 0.683)
    c = np.abs(1 - gain * z**lead * g)
    return f[np.argmax(c >= 1)]


def test_learnable_bandwidth_of_eq_12_is_paper_000s_13_7_hz():
    fb = analysis.learnable_bandwidth(plants.tt3000(), gain=1.0, lead=5)
    assert fb == pytest.approx(13.7, abs=0.1)
    assert fb == pytest.approx(_brute_force_band(1.0, 5), abs=2e-4)


@pytest.mark.parametrize(("gain", "lead"), [(0.5, 5), (1.0, 3), (1.0, 7), (0.3, 0)])
def test_learnable_bandwidth_equals_an_independent_computation(gain, lead):
    fb = analysis.learnable_bandwidth(plants.tt3000(), gain=gain, lead=lead)
    assert fb == pytest.approx(_brute_force_band(gain, lead), abs=2e-4)


def test_a_compensator_callable_or_agent_equals_the_lead_parameter():
    dt = 0.01
    lead5 = lambda f: np.exp(2j * np.pi * f * dt * 5)  # noqa: E731

    class Agent:
        def frequency_response(self, f_hz, dt):
            return 0.8 * np.exp(2j * np.pi * np.asarray(f_hz) * dt * 5)

    a = analysis.learnable_bandwidth(plants.tt3000(), gain=0.8, lead=5)
    assert analysis.learnable_bandwidth(
        plants.tt3000(), gain=0.8, compensator=lead5
    ) == pytest.approx(a)
    assert analysis.learnable_bandwidth(plants.tt3000(), compensator=Agent()) == pytest.approx(a)


def test_contraction_curve_is_eq_6():
    f = np.array([1.0, 10.0, 20.0])
    z = np.exp(2j * np.pi * f * 0.01)
    expected = np.abs(1 - z**5 * 0.02277 * z / (z**2 - 1.659 * z + 0.683))
    np.testing.assert_allclose(analysis.contraction(plants.tt3000(), f, lead=5), expected)


def _phase_joint5(f):
    w = 2 * np.pi * f
    return np.arctan2(-0.5967 * w, 564.5) - np.arctan2(61.34 * w, 603.5 - w**2)


def test_utmost_learnable_bandwidth_of_crs465_joint5_is_about_4_hz():
    fu = analysis.utmost_learnable_bandwidth(plants.crs465(5))
    assert fu == pytest.approx(4.0, abs=0.5)
    exact = optimize.brentq(lambda f: _phase_joint5(f) + np.pi / 2, 0.1, 50.0)
    assert fu == pytest.approx(exact, rel=1e-3)


def test_non_minimum_phase_joint5_phase_starts_at_zero_not_360_degrees():
    f = np.geomspace(1e-3, 100.0, 400)
    phase = analysis.compensated_phase(plants.crs465(5), f)
    assert abs(phase[0]) < 1e-3
    np.testing.assert_allclose(phase, np.unwrap(_phase_joint5(f)), atol=1e-12)
    assert phase[-1] < -np.pi  # the RHP zero adds lag beyond the two poles' −180°


def test_derivative_compensation_widens_the_utmost_band():
    derivative = lambda f: 2j * np.pi * f  # noqa: E731  s: +90°
    plain = analysis.utmost_learnable_bandwidth(plants.crs465(5))
    compensated = analysis.utmost_learnable_bandwidth(
        plants.crs465(5), compensator=derivative, f_max=500.0
    )
    # with +90° the strip is left where θ_p = −180°
    exact = optimize.brentq(lambda f: _phase_joint5(f) + np.pi, 5.0, 400.0)
    assert compensated > 5 * plain
    assert compensated == pytest.approx(exact, rel=1e-3)


def test_norrlof_condition_with_and_without_a_cutoff():
    lead5 = lambda f: np.exp(2j * np.pi * f * 0.05)  # noqa: E731
    check = analysis.norrlof_condition(plants.tt3000(), lead5)
    assert not check.holds and 13.6 < check.worst_hz < 50.0
    cutoff = lambda f: (np.asarray(f) <= 10.0).astype(float)  # noqa: E731
    assert analysis.norrlof_condition(plants.tt3000(), lead5, cutoff).holds


def test_lifted_check_of_a_static_gain_and_a_probed_agent():
    static = signal.dlti([0.5], [1.0], dt=0.01)
    check = analysis.lifted_check(static, np.eye(20), 20)
    assert check.sigma_max == pytest.approx(0.5) and check.monotone and check.converges

    class Lead1:
        def reset(self, reference, dt):
            self.u = reference.copy()
            return self.u

        def update(self, error):
            shifted = np.vstack([error[1:], error[-1:]])
            self.u = self.u + shifted
            return self.u

    p = 30
    expected = np.eye(p, k=1)
    expected[-1, -1] = 1.0
    np.testing.assert_array_equal(analysis.learning_matrix(Lead1(), p, 0.01), expected)
    check = analysis.lifted_check(plants.tt3000(), Lead1(), p)
    g = plants.markov_matrix(plants.tt3000(), p)
    np.testing.assert_allclose(check.matrix, np.eye(p) - g @ expected)
    # relative degree 1: e(0) cannot be changed, its unit row is left out of the verdicts
    assert check.relative_degree == 1
    assert np.abs(np.linalg.eigvals(check.matrix)).max() == pytest.approx(1.0)
    block = np.eye(p - 1) - g[1:, :] @ expected[:, 1:]
    assert check.sigma_max == pytest.approx(np.linalg.norm(block, 2))
    assert check.spectral_radius == pytest.approx(np.abs(np.linalg.eigvals(block)).max())
    assert check.converges  # lead 1 learns eq. 12's reachable samples


def test_lifted_check_separates_convergence_from_monotone_decay():
    # γ = 3 on eq. 12 with lead 1: |1 − γ z G| > 1 at DC (1 − 3·0.949 = −1.85), so the error
    # norm grows; but the reachable block is triangular with diagonal 1 − γ·h(1) = 0.93, so on
    # a finite trial it still converges in the end (the classic lifted-ILC result)
    check = analysis.lifted_check(plants.tt3000(), 3.0 * np.eye(40, k=1), 40)
    assert check.spectral_radius == pytest.approx(1 - 3.0 * 0.02277)
    assert check.converges and not check.monotone
    assert check.sigma_max > 1.5


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (
            lambda: analysis.learnable_bandwidth(plants.tt3000(), lead=2.5),
            "lead must be an integer",
        ),
        (
            lambda: analysis.learnable_bandwidth(plants.crs465(1), lead=3),
            "a lead in samples needs dt",
        ),
        (lambda: analysis.learnable_bandwidth(plants.tt3000(), f_max=80.0), "above the Nyquist"),
        (
            lambda: analysis.learnable_bandwidth(plants.tt3000(), dt=0.001),
            "discrete plant has dt=0.01",
        ),
        (
            lambda: analysis.learnable_bandwidth(
                plants.tt3000(), compensator=lambda f: np.ones((f.size, 3))
            ),
            "pass joint= to pick one",
        ),
        (
            lambda: analysis.compensated_phase(plants.tt3000(), np.array([2.0, 1.0])),
            "strictly increasing",
        ),
        (lambda: analysis.lifted_check(plants.crs465(1), np.eye(3), 3), "needs dt"),
        (lambda: analysis.lifted_check(plants.tt3000(), np.eye(3), 4), r"shape \(4, 4\)"),
    ],
)
def test_analysis_errors(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_the_env_discretized_plant_can_be_analysed_directly():
    zoh = plants.to_discrete(plants.crs465(5), 0.001)
    continuous = analysis.utmost_learnable_bandwidth(plants.crs465(5), f_max=500.0)
    discrete = analysis.utmost_learnable_bandwidth(zoh)
    # ZOH adds half a sample of delay: a little less phase margin than the s-domain model
    expected = optimize.brentq(
        lambda f: _phase_joint5(f) - np.pi * f * 0.001 + np.pi / 2, 0.1, 50.0
    )
    assert discrete < continuous
    assert discrete == pytest.approx(expected, rel=0.01)
