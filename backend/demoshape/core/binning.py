"""Binning of a scalar feature into equal intervals (paper §III-B.1, eq. 1).

Intervals are left-closed, ``[l_k, r_k)``, except the last one, which also holds the top edge
of the valid range. Values outside the valid range follow an explicit :class:`OutsideRule`;
a value on an interior edge follows an :class:`EdgeRule`. The default, ``robust``, puts a
measured 0.7 m in ``[0.7, 0.9)`` although ``(0.7 - 0.3) / 0.2`` is 1.9999... in binary floating
point; its price is that a value within a relative 1e-9 below an edge counts above it.
``truncate`` is the paper's own arithmetic, kept to reproduce its printed backward table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import ArrayLike, NDArray

# Relative slack when testing a value against an interval edge: measured distances such as
# 0.7 m land a hair below their edge in binary floating point ((0.7 - 0.3) / 0.2 = 1.9999...).
_EDGE_EPS = 1e-9


class OutsideRule(StrEnum):
    """What to do with a feature value outside the valid range.

    ``error`` raises :class:`OutOfRangeError` (the default); ``clip`` assigns it to the nearest
    edge interval; ``ignore`` returns ``-1`` so that counting skips it.
    """

    ERROR = "error"
    CLIP = "clip"
    IGNORE = "ignore"


class EdgeRule(StrEnum):
    """How a value on an interior interval edge is assigned.

    ``robust`` (the default) counts it in the interval the edge opens, with a relative slack
    of 1e-9 of an interval for the floating-point error of ``(x - low) / width``; ``truncate``
    takes ``floor((x - low) / width)`` as computed in float64, without slack, as the paper's
    analysis did (0.7 m then lands in ``[0.5, 0.7)``). Both rules treat the valid range, its
    tolerance and the top edge alike.
    """

    ROBUST = "robust"
    TRUNCATE = "truncate"


class OutOfRangeError(ValueError):
    """A feature value lies outside the valid range and the rule is ``error``."""


@dataclass(frozen=True)
class Binning:
    """Valid range ``[low, high]`` of a feature split into intervals of length ``width``.

    ``tolerance`` (feature units) widens the valid range on both sides: a value within it of an
    edge counts in the edge interval whatever the rule (e.g. a ball that lands on the line).
    """

    low: float
    high: float
    width: float
    outside: OutsideRule = OutsideRule.ERROR
    tolerance: float = 0.0
    edge: EdgeRule = EdgeRule.ROBUST

    def __post_init__(self) -> None:
        for name in ("low", "high", "width", "tolerance"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be a finite number")
        if self.width <= 0:
            raise ValueError("width must be positive")
        if self.high <= self.low:
            raise ValueError("high must be greater than low")
        if self.tolerance < 0:
            raise ValueError("tolerance must not be negative")
        span = (self.high - self.low) / self.width
        if not math.isfinite(span):
            raise ValueError(f"the range [{self.low}, {self.high}] holds too many intervals")
        if abs(span - round(span)) > 1e-6 * max(1.0, span):
            raise ValueError(
                f"the range [{self.low}, {self.high}] is not a whole number of intervals "
                f"of length {self.width}"
            )
        object.__setattr__(self, "outside", OutsideRule(self.outside))
        object.__setattr__(self, "edge", EdgeRule(self.edge))

    @property
    def n_bins(self) -> int:
        """Number of intervals N_intv."""
        return round((self.high - self.low) / self.width)

    @property
    def edges(self) -> NDArray[np.float64]:
        """The N + 1 interval edges, from ``low`` to ``high``."""
        return self.low + self.width * np.arange(self.n_bins + 1, dtype=np.float64)

    @property
    def centres(self) -> NDArray[np.float64]:
        """The N interval centres, in feature units."""
        return self.low + self.width * (np.arange(self.n_bins, dtype=np.float64) + 0.5)

    @property
    def _edge_slack(self) -> float:
        """What :class:`EdgeRule` adds to a position (interval units) before flooring it."""
        return _EDGE_EPS if self.edge is EdgeRule.ROBUST else 0.0

    def normalise(self, values: ArrayLike) -> NDArray[np.float64]:
        """The normalised feature phi / l_bin of §III-B.1."""
        return np.asarray(values, dtype=np.float64) / self.width

    def position(self, values: ArrayLike) -> NDArray[np.float64]:
        """Position along the binned axis in interval units: 0 at ``low``, N at ``high``."""
        return (np.asarray(values, dtype=np.float64) - self.low) / self.width

    def contains(self, values: ArrayLike) -> NDArray[np.bool_]:
        """Whether each value lies in the valid range (widened by ``tolerance``)."""
        v = np.asarray(values, dtype=np.float64)
        slack = self.tolerance + _EDGE_EPS * self.width
        return np.isfinite(v) & (v >= self.low - slack) & (v <= self.high + slack)

    def interval_of(self, value: float) -> int | None:
        """The interval of one value, or ``None`` outside the (widened) valid range.

        The same rule as :meth:`contains` and :meth:`index`, in float arithmetic: numpy's
        per-call overhead is most of the cost for one value, as at every submission.
        """
        slack = self.tolerance + _EDGE_EPS * self.width
        if not (math.isfinite(value) and self.low - slack <= value <= self.high + slack):
            return None
        index = math.floor((value - self.low) / self.width + self._edge_slack)
        return min(max(index, 0), self.n_bins - 1)

    def index(self, values: ArrayLike) -> NDArray[np.int64]:
        """Interval index (0-based) of each value; ``-1`` for ignored out-of-range values."""
        v = np.asarray(values, dtype=np.float64)
        if not np.all(np.isfinite(v)):
            raise ValueError("feature values must be finite numbers")
        inside = self.contains(v)
        if self.outside is OutsideRule.ERROR and not inside.all():
            bad = v[~inside].ravel()[0]
            raise OutOfRangeError(
                f"feature value {bad:g} is outside the valid range [{self.low:g}, {self.high:g}]"
            )
        idx = np.floor(self.position(v) + self._edge_slack).astype(np.int64)
        idx = np.clip(idx, 0, self.n_bins - 1)
        if self.outside is OutsideRule.IGNORE:
            idx = np.where(inside, idx, -1)
        return idx

    def counts(self, values: ArrayLike) -> NDArray[np.int64]:
        """Discrete distribution D of eq. 1: how many values fall in each interval."""
        idx = self.index(np.atleast_1d(np.asarray(values, dtype=np.float64)))
        return np.bincount(idx[idx >= 0], minlength=self.n_bins).astype(np.int64)
