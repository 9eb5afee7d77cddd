"""Paper 000 reproduced: Zhang, Wang, Ye, "Wavelet transform-based frequency tuning ILC".

The paper's experiments (Sec. IV, a SEIKO TT3000 joint at dt = 0.01 s, γ = 1, l = 5) are rerun
on its identified model (eq. 12, ``ILCLinear-v0`` with ``plant="tt3000"``) and on the simulated
SCARA (``ILCScara-v0``, whose shoulder loop is built to resemble eq. 12):

- Fig. 6: |1 − z^5 G| and the learnable bandwidth (eq. 6), for eq. 12 and for the model
  identified from ``ILCScara-v0``;
- Fig. 8: f_b = 25 Hz, conventional ILC against the tuning law with M = 2, 3, 4;
- Figs. 9/10 (Experiment 1): f_b = 15 Hz, M = 3, the "cosine" turn; and the f_b = 17 Hz run
  the paper describes without a figure;
- Fig. 12 (Experiment 2, with Figs. 13/14): the multi-frequency trajectory, f_b = 17 Hz, M = 4;
- the conclusion's "f_b can be chosen in a broader region": onset against f_b.

:func:`run` writes the figures and ``claims.md`` (see :mod:`ilc_gym.reproduce.claims`).
Divergence onset is ``History.divergence_onset`` (the first trial whose RMS exceeds twice the
running minimum). The open choices are the fields of :class:`Settings`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ilc_gym import analysis, plants
from ilc_gym.agents import PhaseLeadILC, WaveletTuningILC
from ilc_gym.plotting import plot_rms
from ilc_gym.plotting._figure import new_figure
from ilc_gym.reproduce._runs import Runner, Setting, band_power, deg, onset_text
from ilc_gym.reproduce.claims import Claim, Reading, verdict, write_claims

__all__ = ["Settings", "run"]

GAIN, LEAD = 1.0, 5
"""Sec. IV: learning gain γ = 1, lead-step l = 5."""
MAPPINGS = ("paper", "hz")


@dataclass(frozen=True)
class Settings:
    """The reproduction's open choices and run lengths.

    Attributes:
        noise_std: measurement noise (rad) of the noisy readings; the linear model is also run
            noise-free.
        window: Hamming window width N (the paper gives none).
        wavelet: PyWavelets wavelet; "db3" is the longest Daubechies filter that allows the
            paper's M = 4 at p = 100 samples (``pywt.dwt_max_level``), used for every M.
        trials: length of the Fig. 8 and Experiment 1 runs (the paper shows 500).
        trials_long: length of the Experiment 2 runs (the paper reports the first and last 500
            of 1000 cycles).
        spectrum_trial: the trial whose error spectrum and command Figs. 13/14 compare.
        scara: also run on ``ILCScara-v0`` (with the "paper" mapping only, to bound run time).
    """

    noise_std: float = 2e-5
    window: int = 21
    wavelet: str = "db3"
    trials: int = 500
    trials_long: int = 1000
    spectrum_trial: int = 300
    scara: bool = True

    def quick(self) -> Settings:
        """A short run for tests: a tenth of the trials, no simulator."""
        return replace(self, trials=50, trials_long=100, spectrum_trial=40, scara=False)


class _Study:
    def __init__(self, settings: Settings, progress: bool) -> None:
        self.s = settings
        self.runner = Runner(progress)
        sigma = settings.noise_std
        self.linear_clean = Setting("eq. 12, σ = 0", "ILCLinear-v0", {"plant": "tt3000"})
        self.linear = Setting(
            f"eq. 12, σ = {sigma:g} rad", "ILCLinear-v0", {"plant": "tt3000", "noise_std": sigma}
        )
        self.scara = Setting(f"ILCScara-v0, σ = {sigma:g} rad", "ILCScara-v0", {"noise_std": sigma})
        self.settings = [self.linear_clean, self.linear] + ([self.scara] if settings.scara else [])

    def mappings(self, setting: Setting) -> tuple[str, ...]:
        return ("paper",) if setting is self.scara else MAPPINGS

    def conventional(self, setting: Setting, cutoff: float, trials: int, reference=None):
        return self.runner.run(
            setting,
            f"conventional {cutoff:g} Hz",
            lambda: PhaseLeadILC(GAIN, LEAD, cutoff, window=self.s.window),
            trials,
            reference=reference,
        )

    def tuning(self, setting, fb, level, mapping, trials, reference=None):
        return self.runner.run(
            setting,
            f"tuning f_b {fb:g} Hz M={level} {mapping}",
            lambda: WaveletTuningILC(
                fb,
                level=level,
                gain=GAIN,
                lead=LEAD,
                window=self.s.window,
                wavelet=self.s.wavelet,
                band_mapping=mapping,
            ),
            trials,
            reference=reference,
        )

    def tuning_readings(self, measure, fb, level, trials, reference=None, *, linear=False):
        """One :class:`Reading` per setting (``linear``: the eq. 12 ones only) and mapping from
        ``measure(history, setting)``."""
        readings = []
        for setting in [self.linear_clean, self.linear] if linear else self.settings:
            for mapping in self.mappings(setting):
                h = self.tuning(setting, fb, level, mapping, trials, reference)
                text, ok = measure(h, setting)
                readings.append(Reading(f"{setting.label}, {mapping!r} mapping", text, ok))
        return tuple(readings)


def _identified_scara_model():
    import gymnasium as gym

    from ilc_gym import identify

    env = gym.make("ILCScara-v0")
    try:
        return identify.closed_loop_model(env, joint=0)
    finally:
        env.close()


def _fig06(out: Path, identified) -> tuple[Path, float, float | None]:
    g = plants.tt3000()
    fb = analysis.learnable_bandwidth(g, gain=GAIN, lead=LEAD)
    f = np.linspace(0.0, 50.0, 2001)
    fig = new_figure(9.0, 3.8)
    full, zoom = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    curves = [("eq. 12", g, fb)]
    fb_sim = None
    if identified is not None:
        fb_sim = analysis.learnable_bandwidth(identified.model, gain=GAIN, lead=LEAD)
        curves.append(("ILCScara-v0 (identified)", identified.model, fb_sim))
    for ax in (full, zoom):
        for label, model, band in curves:
            c = analysis.contraction(model, f, gain=GAIN, lead=LEAD)
            (line,) = ax.plot(f, 20 * np.log10(c), label=f"{label}: {band:.2f} Hz")
            ax.axvline(band, color=line.get_color(), ls=":", lw=1)
        ax.axhline(0.0, color="k", lw=0.8, ls="--")
        ax.set_xlabel("frequency (Hz)")
        ax.grid(True, alpha=0.3)
    full.set_ylabel(r"$|1 - z^5 G|$ (dB)")
    full.set_title("(a) Bode magnitude")
    zoom.set_xlim(10, 18)
    zoom.set_ylim(-0.6, 0.4)
    zoom.set_title("(b) zoomed")
    full.legend(fontsize="small")
    fig.suptitle("Fig. 6: learnable bandwidth, γ = 1, l = 5")
    fig.tight_layout()
    path = out / "fig06_contraction.png"
    fig.savefig(path, dpi=90)
    return path, fb, fb_sim


def _panel_figure(title: str, panels: list[tuple[str, dict]], path: Path, cols: int = 2) -> Path:
    rows = -(-len(panels) // cols)
    fig = new_figure(5.0 * cols, 3.4 * rows)
    for i, (subtitle, histories) in enumerate(panels):
        plot_rms(histories, ax=fig.add_subplot(rows, cols, i + 1), title=subtitle)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    return path


def _ratio(a: float, b: float) -> float:
    return float(a / b) if b > 0 else float("inf")


def run(out: str | Path, settings: Settings | None = None, *, progress: bool = False) -> Path:
    """Rerun paper 000's experiments; write the figures and ``claims.md`` to ``out``.

    Returns the path of ``claims.md``.
    """
    s = settings or Settings()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    st = _Study(s, progress)
    claims: list[Claim] = []

    # ---- Fig. 6: the learnable bandwidth of eq. 12 (and of the simulator's identified loop)
    identified = _identified_scara_model() if s.scara else None
    _, fb, fb_sim = _fig06(out, identified)
    claims.append(
        Claim(
            "0.1",
            "Sec. IV, Fig. 6",
            "With γ = 1, l = 5 and model (12) the learnable bandwidth is approximately 13.7 Hz.",
            f"eq. 6 on eq. 12: {fb:.2f} Hz",
            verdict(abs(fb - 13.7) < 0.1),
        )
    )
    if identified is not None:
        claims.append(
            Claim(
                "0.2",
                "Sec. IV-B, Experiment 1",
                "The model is inaccurate: the robot's actual learnable bandwidth is 15 Hz, not "
                "the model's 13.7 Hz (the simulator stands in for the robot).",
                f"ILCScara-v0 loop identified (order 2, fit {identified.fit:.3f}): learnable "
                f"bandwidth {fb_sim:.2f} Hz — between the model's 13.65 Hz and the robot's "
                "15 Hz; the simulator is not the TT3000, so this only checks that a realistic "
                "loop shifts the band by about a hertz",
                verdict(False, partly=13.65 < fb_sim < 16.0),
            )
        )

    # ---- Fig. 8: f_b = 25 Hz, conventional vs M = 2, 3, 4
    n = s.trials
    conv25 = {st_.label: st.conventional(st_, 25.0, n) for st_ in st.settings}
    claims.append(
        Claim(
            "0.3",
            "Sec. IV-A, Fig. 8(a)",
            "With f_b = 25 Hz (far above 13.7 Hz) conventional ILC diverges at about the 50th "
            "cycle.",
            readings=tuple(
                Reading(
                    label,
                    onset_text(h),
                    verdict(
                        h.divergence_onset is not None and 25 <= h.divergence_onset <= 100,
                        partly=h.divergence_onset is not None,
                    ),
                )
                for label, h in conv25.items()
            ),
        )
    )

    def fig8_reading(level, rule):
        readings = []
        for setting in st.settings:
            for mapping in st.mappings(setting):
                h = st.tuning(setting, 25.0, level, mapping, n)
                coarse = st.tuning(setting, 25.0, 2, mapping, n)
                readings.append(
                    Reading(
                        f"{setting.label}, {mapping!r} mapping",
                        onset_text(h),
                        rule(h.divergence_onset, coarse.divergence_onset),
                    )
                )
        return tuple(readings)

    def _m2(onset, _):
        if onset is None:
            return "does not hold"
        return verdict(75 <= onset <= 300, partly=True)

    def _m3(onset, coarse):
        much_later = onset is None or (coarse is not None and onset >= 2 * coarse)
        return verdict(much_later, partly=onset is None or coarse is None or onset > coarse)

    claims.append(
        Claim(
            "0.4",
            "Sec. IV-A, Fig. 8(b)",
            "Level M = 2: the coarse adjustment leads learning to divergence at about the 150th "
            "cycle (later than conventional ILC).",
            readings=fig8_reading(2, _m2),
        )
    )
    claims.append(
        Claim(
            "0.5",
            "Sec. IV-A, Fig. 8(c)",
            "Level M = 3 reduces the divergent trend drastically (no divergence, or at least "
            "twice as late as with M = 2).",
            readings=fig8_reading(3, _m3),
        )
    )
    claims.append(
        Claim(
            "0.6",
            "Sec. IV-A, Fig. 8(d)",
            "Level M = 4: no divergence trend in the first 500 cycles.",
            readings=fig8_reading(4, lambda onset, _: verdict(onset is None)),
        )
    )
    panels = []
    for title, level in (
        ("(a) conventional, 25 Hz", None),
        ("(b) M = 2", 2),
        ("(c) M = 3", 3),
        ("(d) M = 4", 4),
    ):
        histories = {}
        for setting in st.settings:
            if level is None:
                histories[setting.label] = conv25[setting.label]
            else:
                for mapping in st.mappings(setting):
                    histories[f"{setting.label}, {mapping}"] = st.tuning(
                        setting, 25.0, level, mapping, n
                    )
        panels.append((title, histories))
    _panel_figure(
        "Fig. 8: influence of the decomposition level (f_b = 25 Hz)",
        panels,
        out / "fig08_levels.png",
    )

    # ---- Experiment 1 (Figs. 9/10): f_b = 15 Hz, M = 3
    window = slice(min(50, n // 2), min(150, n))

    def steady(h) -> float:
        return float(np.median(h.rms[window]))

    def roughness(h) -> float:
        r = h.rms[window]
        return float(np.std(r) / np.mean(r))

    def exp1_ratio(h, setting):
        c = st.conventional(setting, 15.0, n)
        ratio = steady(h) / steady(c)
        text = (
            f"steady state (median RMS, trials {window.start}–{window.stop - 1}): tuning "
            f"{deg(steady(h)):.2e}°, conventional {deg(steady(c)):.2e}° (ratio {ratio:.2f}); "
            f"conventional {onset_text(c)}, tuning {onset_text(h)}"
        )
        return text, verdict(0.7 <= ratio <= 1.0, partly=ratio < 0.7)

    claims.append(
        Claim(
            "0.7",
            "Sec. IV-B, Fig. 9",
            "f_b = 15 Hz, M = 3: after learning reaches steady state both methods give "
            "comparable accuracy, the proposed method about 10 % better.",
            readings=st.tuning_readings(exp1_ratio, 15.0, 3, n),
        )
    )

    def exp1_peaks(h, setting):
        c = st.conventional(setting, 15.0, n)
        rc, rt = roughness(c), roughness(h)
        text = (
            f"trial-to-trial spread of the RMS (std/mean, trials {window.start}–"
            f"{window.stop - 1}): conventional {rc:.3f}, tuning {rt:.3f}"
        )
        return text, verdict(rc > 1.2 * rt, partly=rc > rt)

    claims.append(
        Claim(
            "0.8",
            "Sec. IV-B, Fig. 9",
            "The RMS error of conventional ILC has many peaks: it suffers from high-frequency "
            "noise and uncertainties.",
            readings=st.tuning_readings(exp1_peaks, 15.0, 3, n),
        )
    )

    def exp1_early(h, setting):
        c = st.conventional(setting, 15.0, n)
        k = [j for j in (5, 10, 20) if j < min(c.trials, h.trials)]
        pairs = ", ".join(f"trial {j}: {deg(c.rms[j]):.2e}° vs {deg(h.rms[j]):.2e}°" for j in k)
        faster = all(c.rms[j] <= h.rms[j] for j in k)
        return f"conventional vs tuning, {pairs}", verdict(faster)

    claims.append(
        Claim(
            "0.9",
            "Sec. IV-B, Fig. 10",
            "In the first 50 cycles conventional ILC converges a bit faster than the tuning "
            "scheme (high-frequency error components enter its learning earlier).",
            readings=st.tuning_readings(exp1_early, 15.0, 3, n),
        )
    )

    def exp1_17(h, setting):
        c = st.conventional(setting, 17.0, n)
        c15 = st.conventional(setting, 15.0, n)
        monotone = h.divergence_onset is None and h.rms[-1] <= 1.5 * h.rms.min()
        quick = c.divergence_onset is not None and (
            c15.divergence_onset is None or c.divergence_onset < c15.divergence_onset
        )
        text = (
            f"conventional 17 Hz {onset_text(c)} (15 Hz: {onset_text(c15)}); tuning "
            f"{onset_text(h)}, final/best RMS {h.rms[-1] / h.rms.min():.2f}"
        )
        return text, verdict(monotone and quick, partly=monotone or quick)

    claims.append(
        Claim(
            "0.10",
            "Sec. IV-B, Experiment 1 (no figure)",
            "With f_b = 17 Hz conventional ILC diverges very quickly while the proposed method "
            "has a monotonic decay of error.",
            readings=st.tuning_readings(exp1_17, 17.0, 3, n, linear=True),
        )
    )
    panels = []
    for title, last in (("Fig. 9: whole run", n), ("Fig. 10: first 50 cycles", min(50, n))):
        histories = {}
        for setting in st.settings:
            histories[f"{setting.label}, conventional"] = _first(
                st.conventional(setting, 15.0, n), last
            )
            for mapping in st.mappings(setting):
                histories[f"{setting.label}, tuning {mapping}"] = _first(
                    st.tuning(setting, 15.0, 3, mapping, n), last
                )
        panels.append((title, histories))
    _panel_figure("Experiment 1: f_b = 15 Hz, M = 3", panels, out / "fig09_10_experiment1.png")

    # ---- Experiment 2 (Figs. 12-14): multi-frequency trajectory, f_b = 17 Hz, M = 4
    m = s.trials_long
    ref = "multi-frequency"
    half = m // 2
    claims.append(
        Claim(
            "0.11",
            "Sec. IV-B, Fig. 12",
            "Multi-frequency trajectory, cutoff 17 Hz: conventional ILC shows a very poor "
            "learning transient and diverges from about the 100th cycle.",
            readings=tuple(
                Reading(
                    setting.label,
                    onset_text(h := st.conventional(setting, 17.0, m, ref)),
                    verdict(
                        h.divergence_onset is not None and 50 <= h.divergence_onset <= 200,
                        partly=h.divergence_onset is not None,
                    ),
                )
                for setting in st.settings
            ),
        )
    )

    def exp2_levels(h, setting):
        first, last = h.rms[:half].min(), h.rms[half:].min() if h.trials > half else np.nan
        text = (
            f"{onset_text(h)}; best RMS in trials 0–{half - 1}: {deg(first):.4f}°, in trials "
            f"{half}–{m - 1}: {deg(last):.4f}° (paper: 0.012° and 0.0091°)"
        )
        stable = h.divergence_onset is None
        improves = bool(np.isfinite(last) and last < 0.95 * first)
        near = bool(np.isfinite(last) and deg(last) <= 1.5 * 0.0091 and deg(first) <= 1.5 * 0.012)
        return text, verdict(stable and improves and near, partly=stable)

    claims.append(
        Claim(
            "0.12",
            "Sec. IV-B, Fig. 12",
            "The tuning scheme (f_b = 17 Hz, M = 4) keeps a good transient, stays stable and "
            "keeps improving: its tracking error reaches 0.012° in the first 500 cycles and "
            "0.0091° in the last 500.",
            readings=st.tuning_readings(exp2_levels, 17.0, 4, m, ref),
        )
    )
    k = s.spectrum_trial

    def at_trial(h, j):
        return min(j, h.trials - 1)

    def exp2_spectrum(h, setting):
        c = st.conventional(setting, 17.0, m, ref)
        pc = band_power(c.errors[at_trial(c, k)], c.dt, (13.0, 17.0))
        pt = band_power(h.errors[at_trial(h, k)], h.dt, (13.0, 17.0))
        ratio = _ratio(pc, pt)
        return (
            f"error power in 13–17 Hz at trial {k}: conventional/tuning = {ratio:.3g}",
            verdict(ratio > 3.0, partly=ratio > 1.0),
        )

    claims.append(
        Claim(
            "0.13",
            "Sec. IV-B, Fig. 13",
            "The power spectrum of the tuning scheme's error is much lower than conventional "
            "ILC's, especially in [13 Hz, 17 Hz].",
            readings=st.tuning_readings(exp2_spectrum, 17.0, 4, m, ref),
        )
    )

    def exp2_input(h, setting):
        from ilc_gym.comparison import high_frequency_energy

        c = st.conventional(setting, 17.0, m, ref)
        ec = high_frequency_energy(c.commands[at_trial(c, k)], c.dt, 12.5)
        et = high_frequency_energy(h.commands[at_trial(h, k)], h.dt, 12.5)
        ratio = _ratio(ec, et)
        return (
            f"command energy above 12.5 Hz at trial {k}: conventional/tuning = {ratio:.3g}",
            verdict(ratio > 3.0, partly=ratio > 1.0),
        )

    claims.append(
        Claim(
            "0.14",
            "Sec. IV-B, Fig. 14",
            "The conventional ILC's input becomes oscillatory with large high-frequency "
            "components while the tuning scheme's input stays smooth.",
            readings=st.tuning_readings(exp2_input, 17.0, 4, m, ref),
        )
    )
    _exp2_figures(st, out, m, k, ref)

    # ---- Conclusion: f_b in a broader region (linear model only, both noise readings)
    fbs = (13.65, 15.0, 17.0, 20.0, 25.0)
    readings = []
    for setting in (st.linear_clean, st.linear):
        for mapping in MAPPINGS:
            rows = []
            wider = True
            for f_b in fbs:
                c = st.conventional(setting, f_b, n)
                t = st.tuning(setting, f_b, 3, mapping, n)
                rows.append(f"{f_b:g} Hz: {_short(c)} / {_short(t)}")
                if c.divergence_onset is None and t.divergence_onset is not None:
                    wider = False
            tuning_ok = sum(
                st.tuning(setting, f, 3, mapping, n).divergence_onset is None for f in fbs
            )
            conv_ok = sum(st.conventional(setting, f, n).divergence_onset is None for f in fbs)
            readings.append(
                Reading(
                    f"{setting.label}, {mapping!r} mapping, M = 3",
                    "onset conventional / tuning: " + "; ".join(rows),
                    verdict(wider and tuning_ok > conv_ok, partly=wider),
                )
            )
    claims.append(
        Claim(
            "0.15",
            "Sec. V",
            "The tuning method allows the estimated learnable bandwidth f_b in a broader region: "
            "it works for f_b where conventional ILC diverges quickly.",
            readings=tuple(readings),
        )
    )

    choices = [
        "Band mapping (step 4): 'paper' = m/2^M · f_b as printed, 'hz' = the region's true upper "
        "frequency m/2^M · f_Nyquist capped at f_b (PyWavelets' regions span 0..Nyquist). Both "
        "readings are shown on eq. 12; the simulator runs 'paper' only, and not the f_b = 17 Hz "
        "variant of Experiment 1 (run time).",
        f"Measurement noise: σ = 0 and σ = {s.noise_std:g} rad (Gaussian, seed 0) on eq. 12; "
        f"σ = {s.noise_std:g} rad on ILCScara-v0.",
        f"Window width N = {s.window} for every filter (not given in the paper); kernels not "
        "normalized (eqs. 8–9 as printed).",
        f"Wavelet '{s.wavelet}' for every M (the paper names none; db4 cannot decompose p = 100 "
        "samples to M = 4). Other tuning-law choices are WaveletTuningILC's defaults "
        "(|component| for the index, preprocessing at f_b, the window at k + l uses f(k + l)).",
        "Lead in true samples (u(k) learns from e(k + 5)); divergence onset = the first trial "
        "whose RMS exceeds twice the running minimum.",
        f"Runs: {n} trials (Fig. 8, Experiment 1), {m} trials (Experiment 2); Figs. 13/14 at "
        f"trial {k}; steady state = median RMS over trials {window.start}–{window.stop - 1}.",
        "Verdict rules: 'about the N-th cycle' holds within a factor 2 of N; 'about 10 % better' "
        "holds for a ratio 0.7–1.0 (partly below 0.7); 'much lower/larger' holds above a "
        "factor 3; Experiment 2's error levels hold within a factor 1.5 of the paper's and "
        "an improvement of at least 5 % from the first to the last half (partly: stable only). "
        "Claims about the TT3000 robot itself can only be partly checked on the simulator.",
    ]
    return write_claims(
        out / "claims.md",
        "Paper 000 — wavelet-packet cutoff-frequency tuning ILC: claims",
        claims,
        choices=choices,
        preamble=(
            "Zhang, Wang, Ye, IEEE T-SMC-B 2005. Rerun on its identified model (eq. 12, "
            "ILCLinear-v0, plant 'tt3000')"
            + (" and on ILCScara-v0" if s.scara else "")
            + " with `ilc-gym reproduce paper-000`; figures in this directory."
        ),
    )


def _first(history, trials: int):
    """The first ``trials`` trials of a history (for Fig. 10's zoom)."""
    from dataclasses import replace as _replace

    k = min(trials, history.trials)
    return _replace(
        history,
        rms=history.rms[:k],
        rms_per_joint=history.rms_per_joint[:k],
        errors=history.errors[:k],
        commands=history.commands[:k],
        diverged=history.diverged[:k],
        trial_seconds=history.trial_seconds[:k],
    )


def _short(h) -> str:
    return "–" if h.divergence_onset is None else str(h.divergence_onset)


def _exp2_figures(st: _Study, out: Path, m: int, k: int, ref: str) -> None:
    histories = {}
    for setting in st.settings:
        histories[f"{setting.label}, conventional"] = st.conventional(setting, 17.0, m, ref)
        for mapping in st.mappings(setting):
            histories[f"{setting.label}, tuning {mapping}"] = st.tuning(
                setting, 17.0, 4, mapping, m, ref
            )
    fig = plot_rms(histories, title="Fig. 12: multi-frequency trajectory, f_b = 17 Hz, M = 4")
    fig.set_size_inches(8.0, 4.5)
    fig.tight_layout()
    fig.savefig(out / "fig12_experiment2.png", dpi=80)

    setting = st.linear
    c = st.conventional(setting, 17.0, m, ref)
    t = st.tuning(setting, 17.0, 4, "paper", m, ref)
    kc, kt = min(k, c.trials - 1), min(k, t.trials - 1)
    fig = new_figure(10.0, 3.8)
    spec, inputs = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for label, h, j in (("conventional", c, kc), ("tuning 'paper'", t, kt)):
        e = h.errors[j][:, 0]
        f = np.fft.rfftfreq(e.size, h.dt)
        spec.semilogy(
            f[1:],
            (np.abs(np.fft.rfft(e)) ** 2 / e.size)[1:] * np.rad2deg(1) ** 2,
            label=f"{label}, trial {j}",
        )
        time = np.arange(e.size) * h.dt
        inputs.plot(time, np.rad2deg(h.commands[j][:, 0]), label=f"{label}, trial {j}")
    inputs.plot(time, np.rad2deg(t.reference[:, 0]), "k--", lw=0.8, label="reference")
    spec.axvspan(13, 17, color="0.85")
    spec.set_xlabel("frequency (Hz)")
    spec.set_ylabel("error power (deg²)")
    spec.set_title(f"Fig. 13: error power spectrum ({setting.label})")
    inputs.set_xlabel("time (s)")
    inputs.set_ylabel("command (deg)")
    inputs.set_title("Fig. 14: input signals")
    for ax in (spec, inputs):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(out / "fig13_14_spectrum_inputs.png", dpi=80)
