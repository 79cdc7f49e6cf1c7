"""Benchmark tables written into the docs by the bench commands themselves (``--markdown FILE``):
each command owns one block of the file, between ``<!-- bench NAME -->`` and ``<!-- /bench NAME -->``,
and replaces only that block (the prose around it is the docs' own); a file without the block gets
it appended. The block names the command that wrote it and its date, so no figure in the docs is
typed by hand."""

from __future__ import annotations

import datetime
import re
import shlex
from pathlib import Path

from ..io.atomic import write_text_atomic


def block(name: str, command: str, body: str, today: datetime.date | None = None) -> str:
    """The block text: its markers, the command and date, then ``body`` (Markdown)."""
    day = (today or datetime.date.today()).isoformat()
    return f"<!-- bench {name} -->\n`{command}` ({day}):\n\n{body.rstrip()}\n<!-- /bench {name} -->"


def write_block(path: str | Path, name: str, text: str) -> None:
    """Put ``text`` (:func:`block`) in place of ``path``'s block ``name`` (appended if it has none)."""
    path = Path(path)
    old = path.read_text(encoding="utf-8") if path.exists() else ""
    pattern = re.compile(rf"<!-- bench {re.escape(name)} -->.*?<!-- /bench {re.escape(name)} -->", re.S)
    new = pattern.sub(lambda _: text, old, count=1) if pattern.search(old) else old.rstrip() + "\n\n" + text + "\n"
    write_text_atomic(path, new)


def table(header: list[str], rows: list[list[str]]) -> str:
    """A Markdown table (cells escaped for ``|``)."""

    def line(cells):
        return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"

    return "\n".join([line(header), line(["---"] * len(header)), *map(line, rows)])


def command_line(argv: list[str]) -> str:
    """``pipeline`` and its arguments ``argv`` as a shell line, without ``--markdown FILE`` (the
    command whose figures a block holds, not where they were written)."""
    words, skip = [], False
    for word in argv:
        if skip:
            skip = False
        elif word == "--markdown":
            skip = True
        elif not word.startswith("--markdown="):
            words.append(word)
    return shlex.join(["pipeline", *words])
