"""The commands docs/ tells a user to type run: every ``pipeline`` line of a bash block in docs/*.md
(the benchmarks aside: they are measurements of minutes, run by hand and written into docs/), on the
test workflow's finished working directory; a line of alternatives (``a|b|c --help``) is each of them."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PIPELINE = str(Path(sys.executable).with_name("pipeline"))


def documented_commands() -> list[str]:
    """Every ``pipeline …`` line of the bash blocks of docs/*.md, its comment cut, the benchmarks
    and the lines with placeholders (``[--seeds K]``) left out, alternatives expanded."""
    out = []
    for doc in sorted((ROOT / "docs").glob("*.md")):
        for block in re.findall(r"```bash\n(.*?)```", doc.read_text(encoding="utf-8"), flags=re.S):
            for line in block.splitlines():
                line = line.split("  #")[0].strip()
                if not line.startswith("pipeline ") or " bench " in f" {line} " or "[" in line:
                    continue
                words = line.split()
                if "|" in words[1]:
                    out += [" ".join([words[0], stage, *words[2:]]) for stage in words[1].split("|")]
                else:
                    out.append(line)
    return out


def test_the_docs_name_commands_to_run():
    commands = documented_commands()
    assert any(c.startswith("pipeline model ") for c in commands) and any("--help" in c for c in commands)


def _run(command: str, cwd: Path, tmp_path: Path) -> None:
    argv = [PIPELINE, *shlex.split(command.replace("/tmp/", f"{tmp_path}/"))[1:]]
    proc = subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, (command, proc.stderr[-2000:])


@pytest.mark.parametrize("command", [c for c in documented_commands() if "data/" in c])
def test_a_documented_command_on_the_data_runs(command, small_workflow, tmp_path):
    """A command that reads a session: on the test workflow's finished working directory."""
    _run(command, small_workflow, tmp_path)


@pytest.mark.parametrize("command", [c for c in documented_commands() if "data/" not in c])
def test_a_documented_command_runs(command, tmp_path):
    """A command that reads no data (a stage's --help, the generated docs): anywhere."""
    _run(command, tmp_path, tmp_path)
