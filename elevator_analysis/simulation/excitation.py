"""A commissioning excitation: a small torque superimposed on the drive's command.

Drive commissioning tools measure a speed loop's frequency response by adding a small,
broadband torque to the torque reference during a ride at constant speed. A
:class:`Excitation` is that torque, a pseudo-random binary sequence (PRBS) or a
logarithmic chirp over a frequency band; a :class:`~elevator_analysis.simulation.cases.Case`
carries it (``excitation=``), and the drive stage of the compiled loop adds it to every
sample's command, before saturation, delay and current loop (docs: theory/identification,
Excitation). A case without one runs exactly as before.

Examples
--------
>>> e = excitation("chirp", amplitude=50.0, band=(1.0, 40.0), start=4.0, duration=8.0)
>>> e.torque(1e-3, 12001)[4000:4003].round(3).tolist()
[0.0, 0.314, 0.629]
>>> excitation("prbs", amplitude=50.0, band=(0.5, 400.0)).check_sampling(2e-3)
Traceback (most recent call last):
...
ValueError: excitation band upper edge must be in (0, 250] Hz (the Nyquist ... got 400
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from elevator_analysis.errors import check_range

__all__ = ["Excitation", "excitation", "EXCITATION_KINDS"]

EXCITATION_KINDS = ("prbs", "chirp")
"""Shapes of an :class:`Excitation`."""

PRBS_BANDWIDTH = 0.4
"""The PRBS bit time is ``PRBS_BANDWIDTH / f_hi``: its spectrum ``sinc²(f T_b)`` is within
3 dB of flat up to about ``0.44 / T_b``, so the band's upper edge is excited evenly."""


@dataclass(frozen=True)
class Excitation:
    """A torque superimposed on the drive's command [N·m].

    Parameters
    ----------
    kind : {"prbs", "chirp"}
        ``prbs``: ``± amplitude`` from a maximal-length shift register, each bit held
        ``0.4 / band[1]`` s, the register long enough that one period covers
        ``1 / band[0]``; ``chirp``: ``amplitude sin φ(t)``, a logarithmic sweep from
        ``band[0]`` to ``band[1]`` over the window.
    amplitude : float
        Torque amplitude [N·m], in [0, 1e5].
    band : tuple of float
        Lower and upper frequency [Hz], ``0 < band[0] ≤ band[1] ≤ 500``; the upper edge must
        also lie below the Nyquist frequency ``1/(2h)`` of the case it excites.
    start : float
        Start of the window [s], in [0, 3600].
    duration : float, optional
        Length of the window [s], in (0, 3600]; ``None``: to the end of the run (a chirp
        then needs one, as its sweep rate depends on it).
    seed : int
        Start state of the PRBS register (whole number ≥ 0; different seeds shift the
        sequence).

    Examples
    --------
    >>> Excitation("prbs", 30.0, (0.5, 50.0)).prbs_shape(1e-3)
    (8, 8)
    """

    kind: str = "prbs"
    amplitude: float = 0.0
    band: tuple[float, float] = (0.5, 50.0)
    start: float = 0.0
    duration: float | None = None
    seed: int = 1

    def __post_init__(self) -> None:
        if self.kind not in EXCITATION_KINDS:
            raise ValueError(f"excitation kind must be one of {EXCITATION_KINDS}, "
                             f"got {self.kind!r}")
        object.__setattr__(self, "amplitude", check_range(
            "excitation amplitude", self.amplitude, "N·m", 0.0, 1e5, low_inclusive=True))
        try:
            lo, hi = (float(b) for b in self.band)
        except (TypeError, ValueError):
            raise ValueError(f"excitation band must be two frequencies (low, high) [Hz], "
                             f"got {self.band!r}") from None
        lo = check_range("excitation band lower edge", lo, "Hz", 0.0, 500.0)
        hi = check_range("excitation band upper edge", hi, "Hz", lo, 500.0,
                         low_inclusive=True)
        object.__setattr__(self, "band", (lo, hi))
        object.__setattr__(self, "start", check_range(
            "excitation start", self.start, "s", 0.0, 3600.0, low_inclusive=True))
        if self.duration is None:
            if self.kind == "chirp":
                raise ValueError("excitation duration [s] is needed by a chirp (its sweep "
                                 "runs over the window), got None")
        else:
            object.__setattr__(self, "duration", check_range(
                "excitation duration", self.duration, "s", 0.0, 3600.0))
        if isinstance(self.seed, bool) or int(self.seed) != self.seed or self.seed < 0:
            raise ValueError(f"excitation seed must be a whole number >= 0, got {self.seed!r}")
        object.__setattr__(self, "seed", int(self.seed))

    def check_sampling(self, h: float, duration: float | None = None) -> None:
        """Check the excitation against a sample period ``h`` [s] (and a run's length).

        Parameters
        ----------
        h : float
            Sample period [s].
        duration : float, optional
            The run's length [s]: the window must start within it.

        Raises
        ------
        ValueError
            The band's upper edge above the Nyquist frequency ``1/(2h)``, or the window
            starting after the run's end.
        """
        nyquist = 0.5 / h
        if self.band[1] > nyquist * (1.0 + 1e-12):
            raise ValueError(f"excitation band upper edge must be in (0, {nyquist:g}] Hz (the "
                             f"Nyquist frequency of h = {h:g} s), got {self.band[1]:g}")
        if duration is not None and self.start >= duration:
            raise ValueError(f"excitation start must be in [0, {duration:g}) s (the run's "
                             f"duration), got {self.start:g}")

    def window_samples(self, h: float) -> int:
        """Samples of the window at sample period ``h`` [s].

        Parameters
        ----------
        h : float
            Sample period [s].

        Returns
        -------
        int
            The window's samples (a very large number for a window that lasts to the run's
            end).
        """
        if self.duration is None:
            return 2 ** 62
        return max(1, int(round(self.duration / h)))

    def prbs_shape(self, h: float) -> tuple[int, int]:
        """The shape of the PRBS at sample period ``h`` [s].

        Parameters
        ----------
        h : float
            Sample period [s].

        Returns
        -------
        tuple of int
            ``(bits, hold)``: the register length (2 … 20) and the samples per bit.
        """
        hold = max(1, int(round(PRBS_BANDWIDTH / (self.band[1] * h))))
        bits = 2
        while bits < 20 and (2 ** bits - 1) * hold * h < 1.0 / self.band[0]:
            bits += 1
        return bits, hold

    def torque(self, h: float, n: int) -> np.ndarray:
        """The excitation at the first ``n`` samples of period ``h`` [s], [N·m], by the same
        compiled law the simulator runs.

        Parameters
        ----------
        h : float
            Sample period [s].
        n : int
            Number of samples, ≥ 0.

        Returns
        -------
        numpy.ndarray
            (n,) torque [N·m].
        """
        import elevator_analysis._kernels.excitation as KE
        from elevator_analysis._kernels.common import records

        self.check_sampling(h)
        rec = records(KE.EXCITATION_DTYPE, 1)
        KE.excitation_setup(rec, [self], h)
        out = np.zeros(int(n))
        if rec.kind[0]:
            KE.excitation_series(rec[0], int(n), out)
        return out

    def to_dict(self) -> dict:
        """Plain ``{field: value}`` (JSON- and TOML-friendly; the band as a list).

        Returns
        -------
        dict
            Every field by name.
        """
        return {"kind": self.kind, "amplitude": self.amplitude, "band": list(self.band),
                "start": self.start, "duration": self.duration, "seed": self.seed}


def excitation(kind: str = "prbs", amplitude: float = 50.0,
               band: tuple[float, float] = (0.5, 50.0), *, start: float = 0.0,
               duration: float | None = None, seed: int = 1) -> Excitation:
    """A torque excitation to superimpose on a ride (a case's ``excitation=``).

    Parameters
    ----------
    kind : {"prbs", "chirp"}
        Pseudo-random binary sequence or logarithmic chirp.
    amplitude : float
        Torque amplitude [N·m], in [0, 1e5] (a few % of the rated torque is usual).
    band : tuple of float
        Frequency band ``(low, high)`` [Hz], within (0, 500] and below the Nyquist
        frequency of the case it excites.
    start : float
        Start of the excitation [s] (after the ride has reached its constant speed).
    duration : float, optional
        Length [s]; ``None`` to the run's end (PRBS only).
    seed : int
        Start state of the PRBS register.

    Returns
    -------
    Excitation

    Examples
    --------
    >>> excitation("prbs", 40.0, (0.5, 50.0), start=3.0).kind
    'prbs'
    """
    return Excitation(kind, amplitude, band, start, duration, seed)

