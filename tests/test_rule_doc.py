"""docs/rules.md is what `pipeline rules-doc` generates from the stages' contracts: each rule's
files and the config keys that rerun it, as the rules pass them."""

from __future__ import annotations

from pathlib import Path

from pipeline.io.config import load_config
from pipeline.rule_doc import RULES, rules_markdown
from pipeline.stages import rule_config

ROOT = Path(__file__).resolve().parents[1]


def test_docs_rules_md_is_current():
    config = load_config(ROOT / "config" / "config.yaml")
    assert (ROOT / "docs" / "rules.md").read_text(encoding="utf-8") == rules_markdown(config)


def test_the_keys_it_lists_are_the_ones_a_rule_passes():
    """For a job of each rule on table_i (the orthogonal session where a session is the job's),
    the config the rule passes its stage holds the top-level sections the page lists, and no other."""
    config = load_config(ROOT / "config" / "config.yaml")
    text = rules_markdown(config)
    for name in RULES:
        section = text.split(f"## `{name}`")[1].split("## `")[0]
        listed = section.split("config keys (what reruns it): ")[1].splitlines()[0]
        tops = {k.strip("`").split(".")[0] for k in listed.split(", ") if k != "none"}
        passed = rule_config(name, config, {"trajectory": "table_i", "session": "orthogonal"})
        assert set(passed) <= tops | {"simulate"}, (name, set(passed), tops)
