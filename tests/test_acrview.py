"""The ACR-View log format: writer/reader round trip and one clear error per malformed kind."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pipeline.acrview import Channel, LogFormatError, format_log, read_log

CHANNELS = [Channel(1, "velocity"), Channel(1, "torque"), Channel(0, "velocity"), Channel(2, "position")]
HEADER = {"controller": "ACR9640", "session": "orthogonal", "run": "3", "started": "2022-03-14T10:22:05"}


def _valid_text(n: int = 6) -> str:
    t = 55208 + np.cumsum(np.r_[0, [23, 26, 31, 30, 22, 40, 17, 35][: n - 1]])
    values = np.column_stack(
        [np.linspace(1204.5, 1300, n), np.linspace(31.25, 20, n), -812.0 * np.ones(n), np.arange(n) * 100.0]
    )
    return format_log(t, CHANNELS, values, HEADER)


def test_round_trip(tmp_path):
    t = np.array([55208, 55231, 55257, 55288, 55318, 55340])
    values = np.array(
        [
            [1204.5, 31.25, -812.0, 12000],
            [1210.0, 31.5, -812.0, 12010],
            [1211.25, 30.0, -811.5, 12021],
            [1209.0, -2.75, 0.0, 12030],
            [0.0, 0.0, 0.0, 12030],
            [-7.5, 100.0, 3.25, 11999],
        ]
    )
    path = tmp_path / "run03.csv"
    path.write_text(format_log(t, CHANNELS, values, HEADER))
    log = read_log(path)
    assert log.channels == tuple(CHANNELS)
    np.testing.assert_array_equal(log.time_ms, t)
    np.testing.assert_array_equal(log.values, values)
    assert log.header["session"] == "orthogonal" and log.header["version"] == "6.2.0"
    frame = log.to_frame()
    assert len(frame) == 24 and set(frame["unit"]) == {"RPM", "% continuous", "counts"}


def test_crlf_and_bom_are_accepted(tmp_path):
    path = tmp_path / "run.csv"
    path.write_bytes(b"\xef\xbb\xbf" + _valid_text().replace("\n", "\r\n").encode())
    log = read_log(path)
    assert log.values.shape == (6, 4)


def _mutate(text: str, old: str, new: str, count: int = 1) -> str:
    assert old in text
    return text.replace(old, new, count)


MALFORMED = {
    "empty file": (lambda t: "", None, "empty file"),
    "no channel declared": (
        lambda t: "\n".join(ln for ln in t.splitlines() if not ln.startswith("; channel")) + "\n",
        None,
        "no channel declared",
    ),
    "missing declaration": (
        lambda t: _mutate(t, "; channel 3: AXIS0 actual velocity [RPM]\n", ""),
        None,
        "numbered 1..3",
    ),
    "duplicated number": (lambda t: _mutate(t, "; channel 3:", "; channel 2:"), 8, "declared twice"),
    "duplicated signal": (lambda t: _mutate(t, "AXIS0 actual velocity", "AXIS1 actual velocity"), 8, "repeats"),
    "unknown quantity": (
        lambda t: _mutate(t, "AXIS0 actual velocity [RPM]", "AXIS0 actual current [A]"),
        8,
        "not a channel",
    ),
    "unknown unit": (lambda t: _mutate(t, "AXIS0 actual velocity [RPM]", "AXIS0 actual velocity [rad/s]"), 8, "unit"),
    "unknown axis": (lambda t: _mutate(t, "AXIS0 actual velocity", "AXIS5 actual velocity"), 8, "unknown axis"),
    "more than four": (
        lambda t: _mutate(
            t,
            "; channel 4: AXIS2 actual position [counts]\n",
            "; channel 4: AXIS2 actual position [counts]\n; channel 5: AXIS2 torque [% continuous]\n",
        ),
        10,
        "at most 4",
    ),
    "column header": (lambda t: _mutate(t, "time [ms],channel 1", "time [s],channel 1"), 10, "column header"),
    "wrong field count": (lambda t: _mutate(t, "55231,", "55231,1.0,"), 12, "fields, expected 5"),
    "non-numeric": (lambda t: _mutate(t, "55257,", "55257,abc"), 13, "is not a number"),
    "NaN value": (lambda t: t.replace(t.splitlines()[13].split(",")[2], "nan", 1), 14, "not a finite number"),
    "time not increasing": (lambda t: _mutate(t, "55288,", "55250,"), 14, "is not after"),
    "wrong encoding": (lambda t: _mutate(t, "ACR9640", "ACR\xe99640"), 2, "not UTF-8"),
    "not a log": (lambda t: "hello,world\n1,2\n", 1, "ACR-View"),
    "time in seconds": (
        lambda t: (
            "\n".join(
                f"{float(ln.split(',')[0]) / 1000:.3f},{ln.split(',', 1)[1]}" if ln[:1].isdigit() else ln
                for ln in t.splitlines()
            )
            + "\n"
        ),
        11,
        "were seconds given?",
    ),
}


@pytest.mark.parametrize("cut", [1, 7, 12])
def test_a_log_cut_off_mid_line_keeps_its_complete_records(tmp_path, cut):
    """An export cut off mid-line (aborted, interrupted): the cut line is dropped, however much of
    it was written (a number cut short would still parse), and every complete record kept."""
    text = _valid_text()
    whole = tmp_path / "whole.csv"
    whole.write_text(text)
    path = tmp_path / "run01.csv"
    path.write_text(text[:-cut])
    full, log = read_log(whole), read_log(path)
    assert full.cut_line is None and log.cut_line == len(text.splitlines())
    np.testing.assert_array_equal(log.time_ms, full.time_ms[:-1])
    np.testing.assert_array_equal(log.values, full.values[:-1])


def test_a_log_cut_off_in_its_first_record_is_an_empty_run(tmp_path):
    lines = _valid_text().splitlines()
    path = tmp_path / "run01.csv"
    path.write_text("\n".join(lines[:10]) + "\n" + lines[10][:4])
    log = read_log(path)
    assert log.cut_line == 11 and log.time_ms.size == 0


def test_a_header_with_no_rows_is_an_empty_run(tmp_path):
    """An aborted recording: the header, no record; segmentation leaves such a run out."""
    path = tmp_path / "run01.csv"
    path.write_text("\n".join(_valid_text().splitlines()[:10]) + "\n")
    log = read_log(path)
    assert log.channels == tuple(CHANNELS) and log.values.shape == (0, 4) and log.time_ms.size == 0


@pytest.mark.parametrize("kind", sorted(MALFORMED))
def test_each_malformed_kind_raises_one_clear_error(tmp_path, kind):
    make, line, fragment = MALFORMED[kind]
    path = tmp_path / "run01.csv"
    text = make(_valid_text())
    if kind == "wrong encoding":
        path.write_bytes(text.encode("latin-1"))
    else:
        path.write_text(text, encoding="utf-8")
    with pytest.raises(LogFormatError) as info:
        read_log(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(str(path) + (f":{line}: " if line else ""))
    assert fragment in message


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(max_size=400))
def test_garbage_bytes_raise_only_log_format_error(tmp_path, data):
    path = tmp_path / "garbage.csv"
    path.write_bytes(data)
    try:
        read_log(path)
    except LogFormatError:
        pass


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(pos=st.integers(0, 2000), junk=st.text(max_size=12), cut=st.booleans())
def test_mutated_logs_parse_or_raise_log_format_error(tmp_path, pos, junk, cut):
    text = _valid_text()
    pos = pos % (len(text) + 1)
    text = text[:pos] if cut else text[:pos] + junk + text[pos:]
    path = tmp_path / "mutated.csv"
    path.write_text(text, encoding="utf-8")
    try:
        log = read_log(path)
    except LogFormatError:
        return
    assert np.all(np.diff(log.time_ms) > 0) and np.isfinite(log.values).all()
    assert 1 <= len(log.channels) <= 4


def test_cli_reports_a_bad_log_in_one_line_with_status_2(tmp_path):
    path = tmp_path / "run01.csv"
    path.write_text(_mutate(_valid_text(), "55257,", "55257,abc"))
    proc = subprocess.run([sys.executable, "-m", "pipeline.cli", "inspect", str(path)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and f"{path}:13:" in proc.stderr and "Traceback" not in proc.stderr
