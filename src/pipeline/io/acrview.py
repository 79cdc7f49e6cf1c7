"""The ACR-View data-capture log format (docs/formats.md, "The ACR-View log format"): writer and strict reader.

A log is UTF-8 text (a BOM and CRLF line ends are accepted), ``;``-prefixed header lines, a column
header and comma-separated rows::

    ; ACR-View 6.2.0 data capture
    ; controller: ACR9640
    ; session: orthogonal
    ; run: 3
    ; started: 2022-03-14T10:22:05
    ; channel 1: AXIS1 actual velocity [RPM]
    ; channel 2: AXIS1 torque [% continuous]
    time [ms],channel 1,channel 2
    55208,1204.5,31.25

Host time stamps in ms, strictly increasing; at most four channels; values at the motor shaft.
Every malformed input raises one :class:`LogFormatError` whose message names the file, the line
and the problem.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import LogFormatError
from .atomic import write_text_atomic

__all__ = ["Channel", "LogFormatError", "RawLog", "format_log", "read_log", "write_text_atomic"]

MAX_CHANNELS = 4
#: the least median interval between records [ms]: ACR-View polls at about 30 ms, a fast logger
#: at 1 ms; far below, the time column holds seconds, not the milliseconds its header names
MIN_MEDIAN_INTERVAL_MS = 0.5
#: quantity -> unit of the channels a log may hold
UNITS = {"actual position": "counts", "actual velocity": "RPM", "torque": "% continuous"}
#: short names of the quantities, as used in tables and configs
SHORT = {"actual position": "position", "actual velocity": "velocity", "torque": "torque"}
LONG = {v: k for k, v in SHORT.items()}

_CHANNEL_RE = re.compile(r"^channel (\d+):\s*(.*?)\s*$")
_SIGNAL_RE = re.compile(r"^AXIS(\d+) (actual position|actual velocity|torque) \[([^\]]*)\]$")
_TITLE_RE = re.compile(r"^ACR-View (\S+) data capture$")


@dataclass(frozen=True)
class Channel:
    """One logged signal: ``axis`` 0-2 (AXIS0 = joint 1) and ``quantity`` (position/velocity/torque)."""

    axis: int
    quantity: str

    @property
    def unit(self) -> str:
        return UNITS[LONG[self.quantity]]

    @property
    def label(self) -> str:
        """The declaration text, e.g. ``AXIS1 actual velocity [RPM]``."""
        return f"AXIS{self.axis} {LONG[self.quantity]} [{self.unit}]"

    @property
    def name(self) -> str:
        """A column name: ``velocity_1`` etc. (joint numbering 1-3)."""
        return f"{self.quantity}_{self.axis + 1}"

    @classmethod
    def parse(cls, text: str) -> Channel:
        """From ``AXIS1 velocity`` or ``AXIS1 actual velocity [RPM]``; ValueError if neither."""
        m = _SIGNAL_RE.match(text.strip())
        if m:
            axis, quantity, unit = int(m.group(1)), m.group(2), m.group(3)
            if UNITS[quantity] != unit:
                raise ValueError(f"unit [{unit}] does not belong to {quantity!r} (expected [{UNITS[quantity]}])")
            return cls(axis, SHORT[quantity])
        m = re.match(r"^AXIS(\d+) (position|velocity|torque)$", text.strip())
        if m:
            return cls(int(m.group(1)), m.group(2))
        raise ValueError(f"not a channel: {text!r}")


@dataclass(frozen=True)
class RawLog:
    """A parsed log: host time [ms] (n,), values (n, channels) in controller units, header fields."""

    path: str
    channels: tuple[Channel, ...]
    time_ms: np.ndarray
    values: np.ndarray
    header: dict[str, str] = field(default_factory=dict)
    lines: dict[str, int] = field(default_factory=dict)  # line of each header key and "channel N"
    cut_line: int | None = None  # the last line, dropped: it has no line end (an export cut off)

    def to_frame(self):
        """Long table (pandas): one row per sample and channel (time_ms, axis, quantity, unit, value)."""
        import pandas as pd

        n, k = self.values.shape
        return pd.DataFrame(
            {
                "time_ms": np.repeat(self.time_ms, k),
                "axis": np.tile([c.axis for c in self.channels], n),
                "quantity": np.tile([c.quantity for c in self.channels], n),
                "unit": np.tile([c.unit for c in self.channels], n),
                "value": self.values.ravel(),
            }
        )


def format_log(
    time_ms: np.ndarray,
    channels: list[Channel],
    values: np.ndarray,
    header: dict[str, str],
    version: str = "6.2.0",
) -> str:
    """The text of a log (``\\n`` line ends). ``header`` keys: controller, session, run, started."""
    if not 1 <= len(channels) <= MAX_CHANNELS:
        raise ValueError(f"a log holds 1 to {MAX_CHANNELS} channels, got {len(channels)}")
    lines = [f"; ACR-View {version} data capture"]
    lines += [f"; {key}: {value}" for key, value in header.items()]
    lines += [f"; channel {i + 1}: {c.label}" for i, c in enumerate(channels)]
    lines.append("time [ms]," + ",".join(f"channel {i + 1}" for i in range(len(channels))))
    fmts = [
        "{:.0f}" if c.quantity == "position" else ("{:.2f}" if c.quantity == "torque" else "{:.3f}") for c in channels
    ]
    for t, row in zip(np.asarray(time_ms), np.asarray(values)):
        lines.append(f"{int(t)}," + ",".join(f.format(v) for f, v in zip(fmts, row)))
    return "\n".join(lines) + "\n"


def _number(text: str, path, lineno: int, column: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise LogFormatError(path, lineno, f"{column}: {text.strip()!r} is not a number") from None
    if not math.isfinite(value):
        raise LogFormatError(path, lineno, f"{column}: {text.strip()!r} is not a finite number")
    return value


def _log_lines(path: Path) -> tuple[list[str], int | None]:
    """The lines of the log at ``path`` (UTF-8 text, a BOM and CR line ends dropped), and the number
    of its last line if that has no line end (then dropped), else None."""
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise LogFormatError(path, None, f"cannot read: {exc.strerror}") from None
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    if not data.strip():
        raise LogFormatError(path, None, "empty file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        lineno = data[: exc.start].count(b"\n") + 1
        raise LogFormatError(path, lineno, f"not UTF-8 text (byte 0x{data[exc.start]:02x})") from None
    if "\x00" in text:
        lineno = text[: text.index("\x00")].count("\n") + 1
        raise LogFormatError(path, lineno, "NUL character: not a text log")
    lines = text.split("\n")
    # a last line without a line end is an export cut off mid-line (aborted, interrupted): its
    # text cannot be trusted (a number cut short still parses), so it is dropped and the
    # complete records before it kept; RawLog.cut_line says so
    cut_line = len(lines) if lines[-1] != "" else None
    return [ln[:-1] if ln.endswith("\r") else ln for ln in lines[:-1]], cut_line


def _declared_channel(
    path: Path, lineno: int, number: int, signal: str, declared: dict[int, tuple[Channel, int]]
) -> Channel:
    """The channel ``number`` that line ``lineno`` declares (``signal``: its text), refused if it is
    not a signal of AXIS0-AXIS2 or repeats the number or the signal of one ``declared`` before it
    (number -> channel, line)."""
    try:
        channel = Channel.parse(signal)
    except ValueError as exc:
        raise LogFormatError(path, lineno, f"channel {number}: {exc}") from None
    if channel.axis not in (0, 1, 2):
        raise LogFormatError(path, lineno, f"channel {number}: unknown axis AXIS{channel.axis} (AXIS0-AXIS2)")
    if number in declared:
        raise LogFormatError(path, lineno, f"channel {number} declared twice (first on line {declared[number][1]})")
    for other, (ch, ln) in declared.items():
        if ch == channel:
            raise LogFormatError(
                path, lineno, f"channel {number} repeats {channel.label} of channel {other} (line {ln})"
            )
    return channel


def _channels_in_order(
    path: Path, declared: dict[int, tuple[Channel, int]], end: int, n_lines: int
) -> tuple[Channel, ...]:
    """The ``declared`` channels (number -> channel, line) in the order of their numbers, refused
    unless there are 1 to MAX_CHANNELS numbered from 1 on; ``end``: the index of the first line
    after the header lines (of ``n_lines``)."""
    if not declared:
        raise LogFormatError(path, end + 1 if end < n_lines else end, "no channel declared")
    n_ch = len(declared)
    if n_ch > MAX_CHANNELS:
        raise LogFormatError(
            path, max(ln for _, ln in declared.values()), f"{n_ch} channels declared, at most {MAX_CHANNELS}"
        )
    if sorted(declared) != list(range(1, n_ch + 1)):
        raise LogFormatError(path, end, f"channels must be numbered 1..{n_ch}, got {sorted(declared)}")
    return tuple(declared[k][0] for k in range(1, n_ch + 1))


def _read_header(path: Path, lines: list[str]) -> tuple[dict[str, str], dict[str, int], tuple[Channel, ...], int]:
    """The header lines' fields (``version`` from the title line), the line of each field and of
    each ``channel N``, the channels in order, and the index of the first line after the header."""
    header: dict[str, str] = {}
    where: dict[str, int] = {}
    declared: dict[int, tuple[Channel, int]] = {}
    if not lines or not lines[0].startswith(";") or not _TITLE_RE.match(lines[0][1:].strip()):
        raise LogFormatError(path, 1, "first line is not '; ACR-View <version> data capture'")
    header["version"] = _TITLE_RE.match(lines[0][1:].strip()).group(1)
    i = 1
    while i < len(lines) and lines[i].startswith(";"):
        body = lines[i][1:].strip()
        lineno = i + 1
        m = _CHANNEL_RE.match(body)
        if m:
            number = int(m.group(1))
            declared[number] = (_declared_channel(path, lineno, number, m.group(2), declared), lineno)
            where[f"channel {number}"] = lineno
        elif ":" in body:
            key, value = body.split(":", 1)
            header[key.strip()] = value.strip()
            where[key.strip()] = lineno
        elif body:
            raise LogFormatError(path, lineno, f"header line is neither 'key: value' nor a channel: {body!r}")
        i += 1
    return header, where, _channels_in_order(path, declared, i, len(lines)), i


def _records(path: Path, rows: list[str], first: int, n_ch: int) -> tuple[np.ndarray, np.ndarray]:
    """The host times [ms] (n,) and values (n, ``n_ch``) of the record ``rows`` (the first on line
    ``first``), refused unless each holds a time and ``n_ch`` finite numbers, the times strictly
    increasing and in ms."""
    time_ms = np.empty(len(rows))
    values = np.empty((len(rows), n_ch))
    for r, line in enumerate(rows):
        lineno = first + r
        fields = line.split(",")
        if len(fields) != n_ch + 1:
            raise LogFormatError(path, lineno, f"{len(fields)} fields, expected {n_ch + 1}")
        time_ms[r] = _number(fields[0], path, lineno, "time")
        for k in range(n_ch):
            values[r, k] = _number(fields[k + 1], path, lineno, f"channel {k + 1}")
        if r and time_ms[r] <= time_ms[r - 1]:
            raise LogFormatError(path, lineno, f"time {fields[0].strip()} ms is not after {time_ms[r - 1]:g} ms")
    if time_ms.size > 2 and (median := float(np.median(np.diff(time_ms)))) < MIN_MEDIAN_INTERVAL_MS:
        raise LogFormatError(
            path, first, f"time stamps {median:.3g} ms apart (median): the column is time [ms]; were seconds given?"
        )
    return time_ms, values


def read_log(path: str | Path) -> RawLog:
    """Parse one ACR-View log strictly; raises :class:`LogFormatError` on any malformed input."""
    path = Path(path)
    lines, cut_line = _log_lines(path)
    header, where, channels, i = _read_header(path, lines)
    n_ch = len(channels)
    if i >= len(lines):
        raise LogFormatError(path, i, "no column header after the header lines")
    expected = ["time [ms]"] + [f"channel {k}" for k in range(1, n_ch + 1)]
    columns = [c.strip() for c in lines[i].split(",")]
    if columns != expected:
        raise LogFormatError(
            path, i + 1, f"column header {lines[i]!r} does not match the declared channels: {','.join(expected)!r}"
        )
    time_ms, values = _records(path, lines[i + 1 :], i + 2, n_ch)
    return RawLog(str(path), channels, time_ms, values, header, where, cut_line)
