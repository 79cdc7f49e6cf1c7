"""The ACR-View log reader of the package's public API (docs/layout.md) (``from pipeline.acrview import read_log``);
the format lives in :mod:`pipeline.io.acrview`."""

from .io.acrview import Channel, LogFormatError, RawLog, format_log, read_log

__all__ = ["Channel", "LogFormatError", "RawLog", "format_log", "read_log"]
