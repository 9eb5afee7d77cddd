"""Paper 002 reproduced: Ye, Tayebi, Liu, "All-pass filtering in iterative learning control".

The experiments of Sec. 5 (a CRS465 robot, six independently learning joints at 1 kHz, the
reference of eq. 22, Table 1's cutoffs) are rerun on the identified joint models (eq. 21,
``ILCLinear-v0`` with ``plant="crs465-jN"``, zero-order hold at dt = 1 ms) and, for the
qualitative comparison of the three D-type laws, on ``ILCScara-v0`` (catalogue defaults):

- Figs. 1–2: the two half-order filters and their all-pass; Fig. 10: the phase of the
  approximate D (α = 1) against the all-pass; Fig. 11: |D_N| against |s|;
- Fig. 3: phase compensation of joint 5 and the utmost learnable bandwidth (eq. 7);
- Fig. 4: the convergence condition |1 − ΓGΦ| of joint 5 for the three laws;
- Figs. 5/6 and 9: RMS histories over 150 iterations for the unit-gain, approximate and
  conventional D-type laws; Figs. 7/8: output and input profiles of joint 5;
- Table 1: the paper's cutoffs against the upper edges of the learnable bands
  (:func:`ilc_gym.agents.catalogue.band_edge`), and a long run for slow divergence.

:func:`run` writes the figures, ``table1.md`` and ``claims.md``. Agents are built by
:mod:`ilc_gym.agents.catalogue` (Table 1 and Sec. 5's gains), so ``ilc-gym compare`` on a
CRS465 joint runs the same laws.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from scipy import signal

from ilc_gym import analysis, plants
from ilc_gym.agents import catalogue
from ilc_gym.comparison import task_from_env, trials_to_fraction
from ilc_gym.plotting import plot_convergence, plot_phase_compensation, plot_rms, plot_semi_filters
from ilc_gym.plotting._figure import new_figure
from ilc_gym.reproduce._runs import Runner, Setting, deg
from ilc_gym.reproduce.claims import Claim, Reading, verdict, write_claims

__all__ = ["Settings", "run"]

JOINTS = (1, 2, 3, 4, 5, 6)
DT = plants.CRS465_DT
LAWS = {
    "unit-gain-d-type": "unit-gain D",
    "approx-d-type": "approximate D",
    "d-type": "conventional D",
}


@dataclass(frozen=True)
class Settings:
    """The reproduction's open choices and run lengths.

    Attributes:
        noise_std: measurement noise (rad) of the main runs (the paper's robot has a
            "reproducibility level"); the campaign claims are also read noise-free.
        trials: iterations of Figs. 5, 6 and 9 (the paper: 150).
        trials_long: iterations of the slow-divergence check of Table 1's cutoffs.
        scara: also compare the three laws on ``ILCScara-v0``.
    """

    noise_std: float = 2e-5
    trials: int = 150
    trials_long: int = 1000
    scara: bool = True

    def quick(self) -> Settings:
        """A short run for tests."""
        return replace(self, trials=30, trials_long=60, scara=False)


def _zoh(joint: int) -> signal.dlti:
    m = plants.to_discrete(plants.crs465(joint), DT)
    return signal.dlti(np.trim_zeros(m.b, "f"), m.a, dt=DT)


def _task(setting: Setting) -> catalogue.Task:
    env = gym.make(setting.env_id, **setting.env_kwargs)
    try:
        return task_from_env(env)
    finally:
        env.close()


class _Study:
    def __init__(self, settings: Settings, progress: bool) -> None:
        self.s = settings
        self.runner = Runner(progress)
        self._tasks: dict[str, catalogue.Task] = {}

    def joint(self, j: int, noisy: bool = True) -> Setting:
        sigma = self.s.noise_std if noisy else 0.0
        return Setting(
            f"J{j}, σ = {sigma:g} rad",
            "ILCLinear-v0",
            {"plant": f"crs465-j{j}", "noise_std": sigma},
        )

    def agent_parameters(self, setting: Setting, law: str, **overrides: Any) -> dict[str, Any]:
        if setting.label not in self._tasks:
            self._tasks[setting.label] = _task(setting)
        return catalogue.default_parameters(law, self._tasks[setting.label], overrides)

    def campaign(self, setting: Setting, law: str, trials: int, **overrides: Any):
        params = self.agent_parameters(setting, law, **overrides)
        key = law + "".join(f" {k}={v}" for k, v in sorted(overrides.items()))
        return self.runner.run(setting, key, lambda: catalogue.build_agent(law, params), trials)

    def agent(self, j: int, law: str, **overrides: Any):
        agent = catalogue.build_agent(law, self.agent_parameters(self.joint(j), law, **overrides))
        agent.reset(np.zeros((1000, 1)), DT)
        return agent


def _response(zpk: signal.ZerosPolesGain, f: np.ndarray) -> np.ndarray:
    return signal.freqz_zpk(zpk.zeros, zpk.poles, zpk.gain, worN=f, fs=1.0 / zpk.dt)[1]


def _save_curves(
    path: Path,
    f: np.ndarray,
    curves: dict[str, np.ndarray],
    *,
    ylabel: str,
    title: str,
    loglog: bool,
) -> None:
    """Curves against frequency (log axis; log magnitude too with ``loglog``), the second and
    later ones dashed, written to ``path``."""
    fig = new_figure(6.4, 4.0)
    ax = fig.add_subplot()
    plot = ax.loglog if loglog else ax.semilogx
    for i, (label, values) in enumerate(curves.items()):
        plot(f, values, "-" if i == 0 else "--", label=label)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=80)


def _filters_claims(st: _Study, out: Path) -> list[Claim]:
    unit = st.agent(5, "unit-gain-d-type")
    approx = st.agent(5, "approx-d-type")
    phi, d1 = unit.filter(DT), approx.filter(DT)
    plot_semi_filters(
        phi, title="Figs. 1-2: approximate s^0.5, 1/(-s)^0.5 and the all-pass"
    ).savefig(out / "fig01_02_semi_filters.png", dpi=80)
    f = np.geomspace(0.1, 499.0, 4000)
    forward = _response(phi, f)
    backward = 1.0 / np.conj(forward)
    allpass = forward / np.conj(forward)
    product_error = float(np.max(np.abs(np.abs(forward * backward) - 1.0)))
    doubling_error = float(
        np.max(np.abs(np.unwrap(np.angle(allpass)) - 2 * np.unwrap(np.angle(forward))))
    )
    band = (f >= 1.5) & (f <= 500.0)
    half_phase = np.degrees(np.angle(forward))
    allpass_phase = np.degrees(np.unwrap(np.angle(allpass)))
    d1_phase = np.degrees(np.unwrap(np.angle(_response(d1, f))))
    phase_gap = float(np.max(np.abs(d1_phase - allpass_phase)[band]))
    centre = int(np.argmin(np.abs(f - np.sqrt(1.5 * 500.0))))
    claims = [
        Claim(
            "2.1",
            "Sec. 3, Fig. 1",
            "The magnitudes of the approximate s^0.5 (forward) and 1/(−s)^0.5 (backward) are "
            "reciprocal: their product is one (unit gain, eq. 8).",
            f"max over 0.1–499 Hz of ||φ|·|1/φ(z⁻¹)| − 1| = {product_error:.1e}",
            verdict(product_error < 1e-9),
        ),
        Claim(
            "2.2",
            "Sec. 4.2, Fig. 2, eq. 13",
            "The all-pass phase is double the half-order filter's; ideally 90° (45° from each "
            "step).",
            f"all-pass phase − 2 × φ's phase: max {doubling_error:.1e} rad; with N = 3 and the "
            f"1.5–500 Hz band the peak is {half_phase[band].max():.1f}° per step and "
            f"{allpass_phase[band].max():.1f}° for the all-pass (at "
            f"{f[band][np.argmax(allpass_phase[band])]:.0f} Hz; {allpass_phase[centre]:.1f}° at "
            "the band centre 27 Hz): band-limited, below the ideal 90°",
            verdict(
                doubling_error < 1e-9 and allpass_phase[band].max() >= 85,
                partly=doubling_error < 1e-9,
            ),
        ),
        Claim(
            "2.3",
            "Sec. 5, Fig. 10",
            "The phase of D_N(s) with α = 1 is nearly the same as that of the all-pass "
            "D_N(s)/D_N(−s) with α = 0.5 (N = 3, 1.5–500 Hz).",
            f"max |difference| over 1.5–499 Hz: {phase_gap:.1f}°",
            verdict(phase_gap < 5.0),
        ),
    ]
    _save_curves(
        out / "fig10_phase.png",
        f,
        {"approximate D, α = 1": d1_phase, "all-pass D_N/D_N(−s), α = 0.5": allpass_phase},
        ylabel="phase (deg)",
        title="Fig. 10: phase of the approximate D and of the all-pass D",
        loglog=False,
    )

    s_mag = 2 * np.pi * f
    d1_mag = np.abs(_response(d1, f))
    _save_curves(
        out / "fig11_magnitude.png",
        f,
        {"approximate s (D_N, α = 1)": d1_mag, "s": s_mag},
        ylabel="magnitude",
        title="Fig. 11: magnitude of the approximate s and of s",
        loglog=True,
    )
    low, high = int(np.argmin(np.abs(f - 1.0))), len(f) - 1
    bins = np.fft.rfftfreq(1000, DT)[1:]
    conventional = st.agent(5, "d-type")
    gains = {
        name: float(np.sqrt(np.mean(np.abs(agent.frequency_response(bins, DT)) ** 2)) / g)
        for name, agent, g in (
            ("unit-gain D (all-pass)", unit, unit.gain),
            ("approximate D", approx, approx.gain),
            ("conventional D (central difference)", conventional, conventional.gain),
        )
    }
    claims.insert(
        0,
        Claim(
            "2.0",
            "Abstract, Sec. 2.2",
            "A unit-gain (all-pass) learning compensator does not amplify noise (nor slow the "
            "learning at any frequency), unlike the derivative, whose gain grows with frequency.",
            "RMS gain of the compensator Φ (without Γ) for white noise over the DFT bins of a "
            "1 s trial at 1 kHz: " + ", ".join(f"{k} {v:.3g}" for k, v in gains.items()),
            verdict(
                abs(gains["unit-gain D (all-pass)"] - 1) < 1e-6
                and min(gains["approximate D"], gains["conventional D (central difference)"]) > 2
            ),
        ),
    )
    claims.append(
        Claim(
            "2.4",
            "Sec. 5, Fig. 11",
            "The approximate derivative attenuates its input significantly at low frequencies "
            "and amplifies it largely at high frequencies; the magnitude of s is much larger "
            "than the approximation's at high frequencies.",
            f"|D_N| = {d1_mag[low]:.3f} at 1 Hz and {d1_mag[high]:.1f} at {f[high]:.0f} Hz "
            f"(gain fixed by the 'unit-centre' scaling: |D_N| = 1 at 27.4 Hz); |s| = "
            f"{s_mag[high]:.0f} at {f[high]:.0f} Hz",
            verdict(d1_mag[low] < 0.1 and d1_mag[high] > 5 and s_mag[high] > 50 * d1_mag[high]),
        )
    )
    return claims


def _bandwidth_claims(st: _Study, out: Path) -> list[Claim]:
    unit = st.agent(5, "unit-gain-d-type")
    phi = unit.filter(DT)

    def half(f):
        return _response(phi, np.asarray(f, dtype=float))

    compensators = {"none": None, "approximate s^0.5": half, "all-pass": unit}
    plot_phase_compensation(
        plants.crs465(5),
        compensators,
        dt=DT,
        f_max=100.0,
        title="Fig. 3: phase compensation of joint 5 (eq. 21)",
    ).savefig(out / "fig03_phase_compensation.png", dpi=80)
    readings = []
    paper = (4.0, 9.0, 35.0)
    for label, model in (
        ("eq. 21 in s (as the paper plots)", plants.crs465(5)),
        ("ZOH model at 1 ms (what the env runs)", _zoh(5)),
    ):
        bands = [
            analysis.utmost_learnable_bandwidth(model, compensator=c, dt=DT)
            for c in compensators.values()
        ]
        close = [abs(b - p) / p for b, p in zip(bands, paper, strict=True)]
        readings.append(
            Reading(
                label,
                " → ".join(f"{b:.2f}" for b in bands) + " Hz",
                verdict(max(close) < 0.15, partly=all(c < 0.3 for c in close[:2])),
            )
        )
    claims = [
        Claim(
            "2.5",
            "Sec. 5, Fig. 3",
            "Joint 5's utmost learnable bandwidth (where the phase crosses −90°) rises from "
            "about 4 Hz (no compensation) to about 9 Hz (approximate s^0.5) and to about 35 Hz "
            "(all-pass).",
            readings=tuple(readings),
        )
    ]
    alphas = (0.5, 0.6, 0.7, 0.8)
    bands = [
        analysis.utmost_learnable_bandwidth(
            _zoh(5), compensator=st.agent(5, "unit-gain-d-type", alpha=a), dt=DT
        )
        for a in alphas
    ]
    claims.append(
        Claim(
            "2.6",
            "Remark 8",
            "s^α/(−s)^α with α > 0.5 introduces more phase compensation and extends the "
            "learnable band further.",
            "utmost learnable bandwidth of joint 5 (ZOH): "
            + ", ".join(f"α = {a:g}: {b:.1f} Hz" for a, b in zip(alphas, bands, strict=True)),
            verdict(all(b2 > b1 for b1, b2 in itertools.pairwise(bands))),
        )
    )

    agents = {LAWS[law]: st.agent(5, law) for law in LAWS}
    plot_convergence(
        _zoh(5),
        agents,
        dt=DT,
        f_max=100.0,
        title="Fig. 4: convergence conditions for joint 5 (ZOH model)",
    ).savefig(out / "fig04_convergence.png", dpi=80)
    f = np.linspace(0.05, 10.0, 400)
    readings = []
    for label, conv_gain in (("ė in s⁻¹ (d/dt)", None), ("ė per sample (Γ·dt)", 0.05 * DT)):
        curves = {}
        for name, agent in agents.items():
            if name == LAWS["d-type"] and conv_gain is not None:
                agent = st.agent(5, "d-type", gain=conv_gain)
            curves[name] = analysis.contraction(_zoh(5), f, compensator=agent, dt=DT)
        distance = {name: float(np.mean(1.0 - c)) for name, c in curves.items()}
        unit_d = distance[LAWS["unit-gain-d-type"]]
        others = [d for n, d in distance.items() if n != LAWS["unit-gain-d-type"]]
        readings.append(
            Reading(
                label,
                "mean of 1 − |1 − ΓGΦ| over 0–10 Hz: "
                + ", ".join(f"{n} {d:.3f}" for n, d in distance.items()),
                verdict(all(unit_d > 2 * d for d in others), partly=unit_d > min(others)),
            )
        )
    claims.append(
        Claim(
            "2.7",
            "Sec. 5, Fig. 4",
            "Below 10 Hz the unit-gain curve |1 − ΓGΦ| is much further from 1 than the "
            "approximate-D and conventional-D curves (faster convergence); the approximate-D "
            "curve stays close to 1 (slow learning).",
            readings=tuple(readings),
        )
    )
    return claims


def _table_1(st: _Study, out: Path) -> Claim:
    rows = [
        "| law | | " + " | ".join(f"J{j}" for j in JOINTS) + " |",
        "|---|---|" + "---|" * len(JOINTS),
    ]
    inside = {"eq. 21 in s": True, "ZOH at 1 ms": True}
    details = []
    for law, name in LAWS.items():
        paper = catalogue.TABLE_1_CUTOFFS_HZ[law]
        rows.append(f"| {name} | Table 1 | " + " | ".join(f"{c:g}" for c in paper) + " |")
        for label, model_of in (("eq. 21 in s", plants.crs465), ("ZOH at 1 ms", _zoh)):
            edges = []
            for j in JOINTS:
                probe = st.agent(j, law, cutoff_hz=0.5 / DT)  # Q = 1: the law's own band
                edges.append(catalogue.band_edge(model_of(j), probe, DT, points=20001))
            rows.append(f"| | band edge, {label} | " + " | ".join(f"{e:.1f}" for e in edges) + " |")
            over = [f"J{j}" for j, c, e in zip(JOINTS, paper, edges, strict=True) if c > e]
            if over:
                inside[label] = False
                details.append(f"{name}, {label}: Table 1 above the edge on {', '.join(over)}")
    (out / "table1.md").write_text(
        "# Paper 002 Table 1: cutoffs (Hz) and the learnable band edges\n\n"
        "Band edge: the first frequency above the minimum of |1 − ΓGΦ| where it reaches 1 "
        "(`catalogue.band_edge`), Table 1's and Sec. 5's gains, no cutoff.\n\n"
        + "\n".join(rows)
        + "\n"
    )
    return Claim(
        "2.8",
        "Sec. 5, Table 1",
        "The cutoffs were tuned starting from the frequencies where |1 − ΓGΦ| = 1 (and "
        "lowered until no slow divergence): Table 1 lies at or below those points.",
        readings=tuple(
            Reading(
                label,
                "; ".join(d for d in details if label in d) or "all at or below",
                verdict(ok, partly=True),
            )
            for label, ok in inside.items()
        ),
    )


def _campaign_claims(st: _Study, out: Path) -> list[Claim]:
    s = st.s
    n = s.trials
    histories = {
        (law, j, noisy): st.campaign(st.joint(j, noisy), law, n)
        for law in LAWS
        for j in JOINTS
        for noisy in (True, False)
    }
    rad_s = {j: st.campaign(st.joint(j), "approx-d-type", n, scaling="rad/s") for j in JOINTS}

    for fig_name, title, law in (
        ("fig05_06_rms_unit_gain.png", "Figs. 5(a)/6(a): unit-gain D-type ILC", "unit-gain-d-type"),
        ("fig05_06_rms_approx.png", "Figs. 5(b)/6(b): approximate D-type ILC", "approx-d-type"),
        ("fig09_rms_conventional.png", "Fig. 9: conventional D-type ILC", "d-type"),
    ):
        fig = plot_rms(
            {f"J{j}": histories[(law, j, True)] for j in JOINTS},
            title=f"{title} (σ = {s.noise_std:g} rad)",
        )
        fig.savefig(out / fig_name, dpi=80)

    def final(law, j, noisy=True):
        return float(histories[(law, j, noisy)].rms[-1])

    claims = []
    readings = []
    for noisy in (True, False):
        finals = [final("unit-gain-d-type", j, noisy) for j in JOINTS]
        if noisy:
            ratios = [v / s.noise_std for v in finals]
            text = "final RMS / σ: " + ", ".join(
                f"J{j} {r:.1f}" for j, r in zip(JOINTS, ratios, strict=True)
            )
            ok = verdict(max(ratios) < 5, partly=min(ratios) < 5)
        else:
            text = "final RMS: " + ", ".join(
                f"J{j} {deg(v):.4f}°" for j, v in zip(JOINTS, finals, strict=True)
            )
            ok = verdict(max(finals) < 5 * s.noise_std, partly=min(finals) < 5 * s.noise_std)
        readings.append(Reading(f"σ = {s.noise_std if noisy else 0:g} rad", text, ok))
    claims.append(
        Claim(
            "2.9",
            "Sec. 5, Figs. 5(a), 6(a)",
            f"With Table 1's cutoffs the unit-gain D-type ILC reaches close to the robot's "
            f"reproducibility level within 150 iterations (here: within 5 σ, σ = "
            f"{s.noise_std:g} rad, the noise standing for the reproducibility level).",
            readings=tuple(readings),
        )
    )

    def ratio_reading(label, approx_of):
        ratios = [float(approx_of(j).rms[-1]) / final("unit-gain-d-type", j) for j in JOINTS]
        diverged = [f"J{j}" for j in JOINTS if approx_of(j).divergence_onset is not None]
        return Reading(
            label,
            "approximate/unit-gain final RMS: "
            + ", ".join(f"J{j} {r:.3g}" for j, r in zip(JOINTS, ratios, strict=True))
            + (f" (the approximate D diverges on {', '.join(diverged)})" if diverged else ""),
            verdict(all(10 <= r <= 100 for r in ratios), partly=all(r > 1 for r in ratios)),
        )

    claims.append(
        Claim(
            "2.10",
            "Sec. 5, Figs. 5(b), 6(b)",
            f"The approximate D-type ILC's RMS errors are one to two orders higher than the "
            f"unit-gain D-type's (after {n} iterations).",
            readings=(
                ratio_reading(
                    "Oustaloup gain 'unit-centre' (|D_N| = 1 at 27.4 Hz)",
                    lambda j: histories[("approx-d-type", j, True)],
                ),
                ratio_reading("Oustaloup gain 'rad/s' (D_N ≈ s)", lambda j: rad_s[j]),
            ),
        )
    )
    speeds = []
    for j in JOINTS:
        unit = trials_to_fraction(histories[("unit-gain-d-type", j, True)].rms)
        approx = trials_to_fraction(histories[("approx-d-type", j, True)].rms)
        speeds.append((j, unit, approx))
    claims.append(
        Claim(
            "2.11",
            "Sec. 5",
            "The approximate D-type learns much more slowly than the unit-gain D-type.",
            "trials to reach 10 % of the initial RMS, unit-gain / approximate: "
            + ", ".join(
                f"J{j} {u if u is not None else '–'} / {a if a is not None else '–'}"
                for j, u, a in speeds
            ),
            verdict(all(u is not None and (a is None or a > 2 * u) for _, u, a in speeds)),
        )
    )
    conv_ratio = [final("d-type", j) / final("unit-gain-d-type", j) for j in JOINTS]
    floors = []
    for j in JOINTS:
        h = histories[("d-type", j, False)]
        cutoff = catalogue.TABLE_1_CUTOFFS_HZ["d-type"][j - 1]
        ref = h.reference[:, 0]
        spectrum = np.fft.rfft(ref)
        spectrum[np.fft.rfftfreq(ref.size, DT) <= cutoff] = 0.0
        floors.append(float(np.sqrt(np.mean(np.fft.irfft(spectrum, ref.size) ** 2))))
    claims.append(
        Claim(
            "2.12",
            "Sec. 5, Fig. 9",
            "Conventional D-type ILC (Γ = 0.05, cutoffs 2–3 Hz) tracks rather poorly.",
            "final RMS conventional/unit-gain: "
            + ", ".join(f"J{j} {r:.0f}" for j, r in zip(JOINTS, conv_ratio, strict=True))
            + "; noise-free final RMS vs the reference's own content above the cutoff (which "
            "the input cutoff removes): "
            + ", ".join(
                f"J{j} {deg(final('d-type', j, False)):.3f}° / {deg(fl):.3f}°"
                for j, fl in zip(JOINTS, floors, strict=True)
            ),
            verdict(min(conv_ratio) > 10, partly=min(conv_ratio) > 2),
        )
    )
    high = {
        j: st.campaign(
            st.joint(j), "d-type", n, cutoff_hz=catalogue.TABLE_1_CUTOFFS_HZ["approx-d-type"][j - 1]
        )
        for j in JOINTS
    }
    diverged = [j for j, h in high.items() if h.divergence_onset is not None]
    worse = [j for j, h in high.items() if h.rms[-1] > final("d-type", j)]
    claims.append(
        Claim(
            "2.13",
            "Sec. 5",
            "Even with Γ = 0.05 the conventional D-type's cutoffs have to be set very low to "
            "keep learning stable.",
            f"with the approximate D's cutoffs (4–10 Hz) instead of Table 1's 2–3 Hz: "
            f"{len(diverged)} of 6 joints diverge within {n} iterations "
            f"({', '.join(f'J{j}' for j in diverged) or 'none'}); final RMS "
            + ", ".join(f"J{j} {deg(h.rms[-1]):.3f}°" for j, h in high.items())
            + f" ({len(worse)} of 6 worse than with Table 1's cutoffs)",
            verdict(len(diverged) >= 3, partly=len(diverged) > 0),
        )
    )
    # Figs. 7/8: output and input profiles of joint 5 (unit-gain, noisy run)
    h = histories[("unit-gain-d-type", 5, True)]
    marks_out = [k for k in (0, 5, 10, 20) if k < h.trials]
    marks_in = sorted({k for k in (0, 5, 10, 50) if k < h.trials} | {h.trials - 1})
    t = np.arange(h.reference.shape[0]) * DT
    fig = new_figure(10.0, 3.8)
    a_out, a_in = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    a_out.plot(t, np.rad2deg(h.reference[:, 0]), "k--", lw=1, label="desired")
    for k in marks_out:
        a_out.plot(t, np.rad2deg(h.reference[:, 0] - h.errors[k][:, 0]), lw=1, label=f"y_{k}")
    for k in marks_in:
        a_in.plot(t, np.rad2deg(h.commands[k][:, 0]), lw=1, label=f"u_{k}")
    a_out.set_title("Fig. 7: output profiles of joint 5")
    a_in.set_title("Fig. 8: input profiles of joint 5")
    for ax in (a_out, a_in):
        ax.set_xlabel("time (s)")
        ax.set_ylabel("deg")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(out / "fig07_08_profiles_j5.png", dpi=80)
    k20 = min(20, h.trials - 1)
    claims.append(
        Claim(
            "2.14",
            "Sec. 5, Fig. 7",
            "At iteration 20 the output of joint 5 differs very little from the desired "
            "trajectory.",
            f"RMS error at iteration {k20}: {deg(h.rms[k20]):.4f}° ({h.rms[k20] / h.rms[0]:.2%} "
            f"of iteration 0's {deg(h.rms[0]):.3f}°)",
            verdict(h.rms[k20] < 0.1 * h.rms[0]),
        )
    )
    k50, last = min(50, h.trials - 1), h.trials - 1
    change = float(
        np.linalg.norm(h.commands[last] - h.commands[k50])
        / np.linalg.norm(h.commands[last] - h.commands[0])
    )
    claims.append(
        Claim(
            "2.15",
            "Sec. 5, Fig. 8",
            "At iteration 50 the input is already close to its final profile (u_50 ≈ u_150).",
            f"‖u_{last} − u_{k50}‖ / ‖u_{last} − u_0‖ = {change:.3f}",
            verdict(change < 0.1),
        )
    )

    # Sec. 5: a smaller gain gives a smaller final error (Wirkander & Longman), joint 5
    gains = (0.1, 0.2, 0.4)
    long_n = s.trials_long
    runs = [st.campaign(st.joint(5), "unit-gain-d-type", long_n, gain=g) for g in gains]
    finals = [float(np.median(h.rms[-100:])) for h in runs]
    earlier = [float(np.median(h.rms[long_n // 2 - 100 : long_n // 2])) for h in runs]
    claims.append(
        Claim(
            "2.16",
            "Sec. 5 (citing Wirkander & Longman)",
            "A smaller learning gain results in a smaller final error level.",
            f"joint 5, unit-gain D, σ = {s.noise_std:g} rad, median RMS of the last 100 of "
            f"{long_n} iterations: "
            + ", ".join(f"Γ = {g:g}: {deg(v):.5f}°" for g, v in zip(gains, finals, strict=True))
            + f" (median of iterations {long_n // 2 - 100}–{long_n // 2 - 1}: "
            + ", ".join(f"{deg(v):.5f}°" for v in earlier)
            + f"; noise σ = {deg(s.noise_std):.5f}°)",
            verdict(finals[0] < finals[1] < finals[2], partly=finals[0] < finals[2]),
        )
    )

    # slow divergence of Table 1's cutoffs over a long run (noise-free)
    long = {j: st.campaign(st.joint(j, False), "unit-gain-d-type", s.trials_long) for j in JOINTS}
    growth = {j: float(h.rms[-1] / h.rms.min()) for j, h in long.items()}
    growing = [j for j, g in growth.items() if g > 1.2]
    claims.append(
        Claim(
            "2.17",
            "Sec. 5",
            "Table 1's cutoffs were tuned so that long-term slow divergence does not happen.",
            f"unit-gain D, σ = 0, {s.trials_long} iterations, final/best RMS: "
            + ", ".join(f"J{j} {g:.2f}" for j, g in growth.items())
            + (f" — {', '.join(f'J{j}' for j in growing)} slowly diverging" if growing else ""),
            verdict(not growing, partly=len(growing) < len(JOINTS)),
        )
    )
    return claims


def _scara_claim(st: _Study, out: Path) -> Claim:
    setting = Setting(
        f"ILCScara-v0, σ = {st.s.noise_std:g} rad", "ILCScara-v0", {"noise_std": st.s.noise_std}
    )
    n = st.s.trials
    histories = {LAWS[law]: st.campaign(setting, law, n) for law in LAWS}
    plot_rms(
        histories, title=f"Paper 002's laws on ILCScara-v0 (catalogue defaults, {n} trials)"
    ).savefig(out / "scara_d_type.png", dpi=80)
    unit, approx = histories[LAWS["unit-gain-d-type"]], histories[LAWS["approx-d-type"]]
    checkpoints = [k for k in (5, 20, 50, n - 1) if k < min(unit.trials, approx.trials)]
    lower = all(unit.rms[k] < approx.rms[k] for k in checkpoints)
    return Claim(
        "2.18",
        "Sec. 5 (on another robot)",
        "The unit-gain D-type reaches a lower error than the approximate D-type in the same "
        "number of iterations (ILCScara-v0 stands in for a second robot; gains 0.5, cutoffs at "
        "the identified loop's band edges).",
        "RMS unit-gain vs approximate: "
        + ", ".join(
            f"trial {k}: {deg(unit.rms[k]):.4f}° vs {deg(approx.rms[k]):.4f}°" for k in checkpoints
        ),
        verdict(lower),
    )


def run(out: str | Path, settings: Settings | None = None, *, progress: bool = False) -> Path:
    """Rerun paper 002's experiments; write the figures, ``table1.md`` and ``claims.md`` to
    ``out``. Returns the path of ``claims.md``."""
    s = settings or Settings()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    st = _Study(s, progress)
    claims = _filters_claims(st, out) + _bandwidth_claims(st, out)
    claims.append(_table_1(st, out))
    claims += _campaign_claims(st, out)
    if s.scara:
        claims.append(_scara_claim(st, out))
    choices = [
        "Models: eq. 21 discretized by zero-order hold at 1 ms (what ILCLinear-v0 runs); the "
        "bandwidth claims are also read on the continuous eq. 21 (what the paper plots).",
        "Oustaloup gain (eq. 18's ω_u is undefined): 'unit-centre' (|D_N| = 1 at √(ω_l ω_h) = "
        "27.4 Hz) by default; 'rad/s' (D_N ≈ s) shown for the approximate D-type. N = 3, "
        "ω_l = 1.5 Hz, ω_h = 500 Hz, bilinear without prewarping.",
        f"Measurement noise σ = {s.noise_std:g} rad (Gaussian, seed 0) for the campaigns, "
        "also read noise-free; the paper's 'reproducibility level' is read as this noise.",
        "Conventional D-type: ė by central differences in s⁻¹ (Fig. 4 also read per sample).",
        "Cutoff on the input by DFT/IDFT, no end extension, u_0 = y_d unfiltered; gains "
        "0.5/0.5/0.5/0.2/0.2/0.2 (unit-gain, approximate) and 0.05 (conventional); Table 1 "
        "cutoffs; reference eq. 22 in degrees.",
        f"Runs: {s.trials} iterations (Figs. 5, 6, 9), {s.trials_long} for slow divergence "
        "(growth = final/best RMS > 1.2).",
        "Verdict rules: 'about X Hz' holds within 15 %; 'one to two orders' holds for ratios "
        "10–100 on every joint; 'much slower' holds when the approximate law needs more than "
        "twice the trials to reach 10 % of the initial RMS.",
    ]
    return write_claims(
        out / "claims.md",
        "Paper 002 — all-pass filtering in ILC (unit-gain D-type): claims",
        claims,
        choices=choices,
        preamble=(
            "Ye, Tayebi, Liu, Automatica 2009. Rerun on the identified CRS465 joint models "
            "(eq. 21, ILCLinear-v0, plant 'crs465-jN')"
            + (" and on ILCScara-v0" if s.scara else "")
            + " with `ilc-gym reproduce paper-002`; figures and table1.md in this directory."
        ),
    )
