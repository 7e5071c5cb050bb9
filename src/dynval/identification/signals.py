"""From a log to the samples identification fits: low-pass, differentiation, parallel filtering, decimation.

Where the log gives no qd or qdd, they come from the positions (Gautier 1997, Swevers et al. 1997; a log with
qd but no qdd has its qd filtered and differenced once; one with qdd but no qd is differenced from q alone):

1. **Cut-off.** ``cutoff`` Hz, or from the data: per joint the frequency below which
   :data:`~dynval.tolerances.SIGNAL_POWER_FRACTION` of the detrended (linear), Hann-windowed position's power
   lies, the largest over the joints that move (a detrended RMS above
   :data:`~dynval.tolerances.SIGNAL_MOVING_FRACTION` of the largest: a held joint's encoder toggling one count has a
   flat spectrum up to Nyquist), times :data:`~dynval.tolerances.SIGNAL_CUTOFF_MARGIN` (at most
   :data:`~dynval.tolerances.SIGNAL_CUTOFF_MAX` of the Nyquist frequency).
2. **Zero-phase low-pass.** A Butterworth filter of order :data:`~dynval.tolerances.SIGNAL_FILTER_ORDER`
   (``scipy.signal.butter``, second-order sections) run forwards and backwards (``sosfiltfilt``): no delay,
   magnitude 1 / (1 + (f / f_c)^(2 order)).
3. **Differentiation.** Central differences of the filtered positions, qd_k = (q_k+1 - q_k-1) / 2h and
   qdd_k = (q_k+1 - 2 q_k + q_k-1) / h^2: their relative error on a sinusoid of frequency f is (2 pi f h)^2 / 6
   and / 12, below 1e-4 for f < rate / 250, where the filter has left the motion (a Savitzky-Golay
   differentiator would add a second smoothing whose passband must be matched to the cut-off; the
   Butterworth filter already fixes the band).
4. **Parallel filtering.** The measured torques go through the same filter, so the regressor's signals and
   tau see the same (zero) delay and attenuation; so does the Coulomb column sign(qd): tau's friction part is
   filtered too, and sign is not band-limited, so its filtered copy is the column that matches.
5. **Rest.** Where a joint is at rest (|qd| below :data:`~dynval.tolerances.SIGNAL_STILL_FRACTION` of its RMS
   speed, and where the filter spreads that rest: the low-passed indicator above
   :data:`~dynval.tolerances.SIGNAL_STILL_SPREAD`) sign(qd) is undefined: :attr:`Samples.still` marks those
   samples, and the estimate leaves that joint's rows out when it models Coulomb friction.
6. **Edges and decimation.** :data:`~dynval.tolerances.SIGNAL_EDGE_PERIODS` periods of the cut-off are dropped
   at each end (the filter's transients), then one sample in ``decimate`` is kept (default
   floor(rate / (:data:`~dynval.tolerances.SIGNAL_DECIMATE_NYQUIST` cut-off)): the decimated Nyquist frequency
   is the cut-off, so few rows are correlated). The rows left are still correlated through the filter (its
   noise's autocorrelation is 0.10 one kept step apart): least squares' covariance is scaled by
   :func:`noise_correlation`, the sum of that autocorrelation over the kept lags (about 1.12 at the default,
   rate / (decimate x 0.9 x 2 cut-off) when every sample is kept; :attr:`Samples.correlation`), so the test
   keeps its level.

When the log gives qd and qdd and no ``cutoff`` is set, nothing is filtered (``decimate`` defaults to 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import tolerances as tol
from ..errors import ParameterError


@dataclass(frozen=True)
class Samples:
    """The samples identification fits: ``t`` (N,) s; ``q``, ``qd``, ``qdd``, ``tau`` (N, n); ``sign`` (N, n) the
    Coulomb column (sign(qd), filtered as tau); and the choices that made them (for the report)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    sign: np.ndarray
    rate: float
    cutoff: float | None
    cutoff_rule: str
    decimate: int
    edge: int
    derivatives: str
    correlation: float = 1.0
    still: np.ndarray | None = None

    def choices(self) -> dict:
        """Every choice of the signal chain, JSON-ready."""
        return {"rate_hz": self.rate, "cutoff_hz": self.cutoff, "cutoff_rule": self.cutoff_rule,
                "filter": (f"Butterworth order {tol.SIGNAL_FILTER_ORDER}, zero phase (sosfiltfilt), on q, tau and "
                           "sign(qd)") if self.cutoff else "none",
                "derivatives": self.derivatives, "edge_samples_dropped": self.edge, "decimate": self.decimate,
                "samples": len(self.t), "covariance_inflation": self.correlation,
                "at_rest": (f"|qd| < {tol.SIGNAL_STILL_FRACTION:g} x the joint's RMS speed"
                            + (f", spread by the filter (above {tol.SIGNAL_STILL_SPREAD:g})" if self.cutoff else ""))}


def spectral_cutoff(t, q) -> tuple[float, str]:
    """The automatic cut-off (module docstring, step 1), Hz, and the rule in words.

    >>> t = np.arange(4000) * 1e-3
    >>> f, rule = spectral_cutoff(t, np.sin(2 * np.pi * 2.0 * t)[:, None])
    >>> round(f, 1)
    22.5
    """
    q = np.asarray(q, dtype=float).reshape(len(t), -1)
    N, h = len(t), float(np.median(np.diff(t)))
    x = q - _linear_fit(q)
    power = np.abs(np.fft.rfft(x * np.hanning(N)[:, None], axis=0)) ** 2
    freq = np.fft.rfftfreq(N, h)
    band = 0.0
    swing = np.sqrt(np.mean(x * x, axis=0))
    idle = swing <= tol.SIGNAL_MOVING_FRACTION * float(swing.max(initial=0.0))
    for j in range(q.shape[1]):
        total = power[1:, j].sum()
        if total <= 0 or idle[j]:
            continue  # a joint that does not move, or only by an encoder's count or two, has no band of its own
        k = int(np.searchsorted(np.cumsum(power[1:, j]) / total, tol.SIGNAL_POWER_FRACTION)) + 1
        band = max(band, float(freq[min(k, len(freq) - 1)]))
    nyquist = 0.5 / h
    if band == 0.0:
        raise ParameterError("log: no joint moves (every position is constant): nothing to identify")
    cutoff = min(tol.SIGNAL_CUTOFF_MARGIN * band, tol.SIGNAL_CUTOFF_MAX * nyquist)
    rule = (f"{tol.SIGNAL_CUTOFF_MARGIN:g} x {band:.4g} Hz, the frequency below which "
            f"{100 * tol.SIGNAL_POWER_FRACTION:g} % of the detrended position power lies (largest over the "
            f"joints" + (f" that move by more than {100 * tol.SIGNAL_MOVING_FRACTION:g} % of the largest swing"
                         if idle.any() else "") + ")"
            + (f", capped at {tol.SIGNAL_CUTOFF_MAX:g} x Nyquist" if cutoff < tol.SIGNAL_CUTOFF_MARGIN * band else ""))
    return cutoff, rule


def _linear_fit(q):
    s = np.arange(len(q), dtype=float)
    A = np.column_stack([np.ones_like(s), s])
    coef, *_ = np.linalg.lstsq(A, q, rcond=None)
    return A @ coef


def edge_samples(rate: float, cutoff: float) -> int | float:
    """Samples dropped at each end of a filtered log (and the odd extension the filter runs over):
    :data:`~dynval.tolerances.SIGNAL_EDGE_PERIODS` periods of the cut-off; ``inf`` for a cut-off so low that the
    count overflows (no log is that long)."""
    edge = tol.SIGNAL_EDGE_PERIODS * rate / cutoff
    return math.ceil(edge) if edge < 2**62 else math.inf


def lowpass(x, rate: float, cutoff: float):
    """x (N, ...) through the zero-phase Butterworth low-pass (module docstring, step 2) along axis 0, over an odd
    extension of :func:`edge_samples` at each end (scipy's default, 27 samples, leaves transients ~1e-2 of the
    signal's derivative there)."""
    from scipy.signal import butter, sosfiltfilt

    sos = butter(tol.SIGNAL_FILTER_ORDER, cutoff, fs=rate, output="sos")
    return sosfiltfilt(sos, x, axis=0, padlen=min(edge_samples(rate, cutoff), len(x) - 1))


def noise_correlation(rate: float, cutoff: float, decimate: int) -> float:
    """The factor by which decimated, low-passed white noise inflates least squares' covariance (module docstring,
    step 6): F = sum over k of rho(k decimate), rho the autocorrelation of the noise after :func:`lowpass` (that of
    the zero-phase filter's impulse response h: (h * h)(m) / (h * h)(0)), for regressors that vary slowly on the
    filter's scale. A brick-wall filter kept at its Nyquist rate would give 1; this Butterworth's rho is 0.10 at one
    decimated step and -0.07 at two, so F is about 1.15 there, and rate / (decimate x 0.9 x 2 cutoff) when every
    sample is kept.

    >>> round(noise_correlation(1000.0, 5.5, 90), 3), round(noise_correlation(1000.0, 5.5, 1), 1)
    (1.125, 101.2)
    """
    half = int(math.ceil(40.0 * rate / cutoff))
    impulse = np.zeros(2 * half + 1)
    impulse[half] = 1.0
    h = lowpass(impulse, rate, cutoff)
    spectrum = np.abs(np.fft.rfft(h, 2 * len(h))) ** 2
    r = np.fft.irfft(spectrum)[:len(h)]  # (h * h)(m), m = 0 .. len(h) - 1
    lags = r[::int(decimate)]
    return float(max(1.0, (lags[0] + 2.0 * lags[1:].sum()) / lags[0]))


def derivatives(q, h: float) -> tuple[np.ndarray, np.ndarray]:
    """qd and qdd of q (N, ...) sampled every h s by central differences (module docstring, step 3); the end
    samples by one-sided differences (they are dropped with the filter's edges).

    >>> t = np.arange(200) * 0.01
    >>> qd, qdd = derivatives(np.sin(t), 0.01)
    >>> bool(abs(qd[100] - np.cos(t[100])) < 1e-5), bool(abs(qdd[100] + np.sin(t[100])) < 1e-5)
    (True, True)
    """
    qd = np.gradient(q, h, axis=0)
    qdd = np.empty_like(q)
    qdd[1:-1] = (q[2:] - 2.0 * q[1:-1] + q[:-2]) / (h * h)
    qdd[0], qdd[-1] = qdd[1], qdd[-2]
    return qd, qdd


def prepare(log, cutoff: float | None = None, decimate: int | None = None) -> Samples:
    """The :class:`Samples` of a :class:`dynval.identification.log.Log` (module docstring)."""
    h = log.step
    rate = 1.0 / h
    derive = log.qd is None or log.qdd is None
    if cutoff is not None:
        c = float(cutoff)
        if not (math.isfinite(c) and 0.0 < c < 0.5 * rate):
            raise ParameterError(f"cutoff: {cutoff!r} Hz; expected a frequency in (0, {0.5 * rate:.6g}) Hz, below the "
                                 f"Nyquist frequency of the log's {rate:.6g} Hz sampling")
        cutoff, rule = c, "set by the user"
    elif derive:
        cutoff, rule = spectral_cutoff(log.t, log.q)
    else:
        rule = "none: the log gives qd and qdd"
    edge = edge_samples(rate, cutoff) if cutoff else 0
    if len(log.t) - 2 * edge < 1:
        need = f"fewer than the {2 * edge} the filter's edges need ({edge} at each end" if math.isfinite(edge) else \
            f"where the filter's edges need more than any log holds ({tol.SIGNAL_EDGE_PERIODS:g} periods at each end"
        raise ParameterError(f"{log.source}: {len(log.t)} samples, {need} for a {cutoff:.4g} Hz cut-off): record "
                             "longer" + (" or raise the cut-off" if rule == "set by the user" else ""))
    if decimate is None:
        decimate = max(1, int(rate / (tol.SIGNAL_DECIMATE_NYQUIST * cutoff))) if cutoff else 1
    elif isinstance(decimate, bool) or not isinstance(decimate, (int, np.integer)) or decimate < 1:
        raise ParameterError(f"decimate: {decimate!r}; expected a whole number >= 1 (keep one sample in that many)")
    if cutoff is None:
        q, qd, qdd, tau = log.q, log.qd, log.qdd, log.tau
        sign, how = np.sign(qd), "from the log"
    else:
        q = lowpass(log.q, rate, cutoff)
        if log.qd is not None and log.qdd is None:  # the log's velocities, filtered; qdd their difference
            qd = lowpass(log.qd, rate, cutoff)
            qdd = np.gradient(qd, h, axis=0)
            how = "qd from the log, filtered; qdd by central differences of it"
        elif derive:
            qd, qdd = derivatives(q, h)
            how = "central differences of the filtered q"
        else:
            qd, qdd = lowpass(log.qd, rate, cutoff), lowpass(log.qdd, rate, cutoff)
            how = "from the log, filtered"
        tau = lowpass(log.tau, rate, cutoff)
        sign = lowpass(np.sign(qd), rate, cutoff)
    rest = (np.abs(qd) < tol.SIGNAL_STILL_FRACTION * np.sqrt(np.mean(qd * qd, axis=0))).astype(float)
    still = (lowpass(rest, rate, cutoff) > tol.SIGNAL_STILL_SPREAD) if cutoff else rest > 0.5
    keep = slice(edge, len(log.t) - edge, int(decimate))
    # filtered noise is correlated over about 1 / (2 cutoff) s: least squares' covariance is too small by this
    # factor (the estimate scales it back), from the filter's own autocorrelation at the kept lags
    correlation = noise_correlation(rate, cutoff, int(decimate)) if cutoff else 1.0
    return Samples(log.t[keep], q[keep], qd[keep], qdd[keep], tau[keep], sign[keep], rate, cutoff, rule,
                   int(decimate), edge, how, correlation, still[keep])
