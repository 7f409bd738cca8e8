"""The docs stay true to the code: generated tables are current, every command names something that exists."""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import docs_tables  # noqa: E402

DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def test_generated_tables_are_the_report_of_the_stored_results():
    for path in DOCS:
        text = path.read_text()
        assert docs_tables.regenerate(text) == text, f"{path.name}: run python tools/docs_tables.py"
    assert docs_tables.BLOCK.search((ROOT / "README.md").read_text()), "the README's headline table is generated"


def test_every_module_and_script_the_docs_name_exists():
    missing = []
    for path in DOCS:
        text = path.read_text()
        for module in set(re.findall(r"python -m ([a-z_][\w.]*\w)", text)):
            if module != "pytest" and importlib.util.find_spec(module) is None:
                missing.append(f"{path.name}: python -m {module}")
        for script in set(re.findall(r"\b((?:benchmarks|tools|scripts)/[\w/]+\.(?:py|sh))", text)):
            if not (ROOT / script).exists():
                missing.append(f"{path.name}: {script}")
    assert missing == []


def test_readme_fits_a_screen_and_no_file_narrates_the_development():
    assert len((ROOT / "README.md").read_text()) <= 10_000
    # the word for a working period of the project's making, spelt in two parts so this file does not use it
    stages = re.compile(r"\bsess(?:ion)s?\b|\bas before\b", re.I)
    hits = []
    for pkg in ("nao_kick", "nao_kick_env", "policies", "train", "eval", "studies", "benchmarks", "tests", "tools"):
        hits += [str(p) for p in sorted((ROOT / pkg).rglob("*.py")) if stages.search(p.read_text())]
    hits += [str(p) for p in DOCS if stages.search(p.read_text())]
    assert hits == []
