"""How the report prints a number: significant digits in positional notation (never an exponent),
an interval with enough digits to tell its ends apart, an angle in degrees."""

from __future__ import annotations

import numpy as np

#: the most significant digits an interval is widened to before it is printed as "± <"
MAX_DIGITS = 8


def _missing(x) -> bool:
    return x is None or not np.isfinite(float(x))


def number(x, n: int = 4, keep: bool = False) -> str:
    """``x`` to ``n`` significant digits, positional (0.00006171, 12340); ``keep``: its trailing
    zeros kept (14.640); none or NaN: empty; infinite: ∞."""
    if x is None or (isinstance(x, float) and np.isnan(x)):
        return ""
    x = float(x)
    if np.isnan(x):
        return ""
    if np.isinf(x):
        return "∞" if x > 0 else "−∞"
    if x == 0.0:
        return "0"
    out = np.format_float_positional(x, precision=n, unique=False, fractional=False, trim="k" if keep else "-")
    return out.rstrip(".")


def digits_apart(low, high, n: int = 4) -> int:
    """The least number of significant digits, from ``n`` to :data:`MAX_DIGITS`, at which ``low``
    and ``high`` print apart; :data:`MAX_DIGITS` + 1 where they never do."""
    for k in range(n, MAX_DIGITS + 1):
        if number(low, k) != number(high, k):
            return k
    return MAX_DIGITS + 1


def interval(low, high, n: int = 4) -> str:
    """``low – high`` with enough digits to tell the ends apart (:func:`digits_apart`); ends the
    same to :data:`MAX_DIGITS` digits: ``± <`` the last digit's place; none: empty."""
    if _missing(low) or _missing(high):
        return ""
    k = digits_apart(low, high, n)
    if k > MAX_DIGITS:
        mid = 0.5 * (float(low) + float(high))
        place = 10.0 ** (np.floor(np.log10(abs(mid))) - MAX_DIGITS + 1) if mid else 0.0
        return f"± <{number(place, 1)}"
    return f"{number(low, k, keep=True)} – {number(high, k, keep=True)}"


def with_interval(value, low, high, n: int = 4) -> str:
    """``value (low – high)``, the value to as many digits as its interval needs (:func:`interval`)."""
    if _missing(value):
        return ""
    if _missing(low) or _missing(high):
        return number(value, n)
    k = min(digits_apart(low, high, n), MAX_DIGITS)
    return f"{number(value, k, keep=True)} ({interval(low, high, n)})"


def deg(radians, n: int = 1) -> str:
    """An angle [rad] in degrees, to ``n`` decimals."""
    if _missing(radians):
        return ""
    return f"{np.rad2deg(float(radians)):.{n}f}°"


def percent(x, n: int = 2, sign: bool = False) -> str:
    """A share [%] to ``n`` decimals (``sign``: with its sign); none or NaN: empty."""
    if _missing(x):
        return ""
    x = float(x) if round(float(x), n) != 0.0 else 0.0  # no "-0.00 %"
    return f"{x:+.{n}f} %" if sign else f"{x:.{n}f} %"


def margin(degrees) -> str:
    """A margin to infeasibility [deg]: ``2.5°``; 0: ``none``; infinite: ``> 45°``; none: empty."""
    if degrees is None or (isinstance(degrees, float) and np.isnan(degrees)):
        return ""
    d = float(degrees)
    if np.isinf(d):
        return "> 45°"
    return "none" if d <= 0.0 else f"{d:.1f}°"
