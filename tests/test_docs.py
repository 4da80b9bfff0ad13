"""The documentation pages: the benchmark tables are what `bhraster docs benchmarks` generates from the
committed JSON."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from bhraster.cli import docs_benchmarks
from bhraster.cli.main import main
from bhraster.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


# ------------------------------------------------------------------------------------------------
# Generated benchmark tables


def test_committed_pages_are_what_the_json_generates():
    pages = docs_benchmarks.generate(DOCS)
    assert {p.name for p in pages} >= {"benchmarks.md", "tables.md"}
    stale = [p.name for p, (old, new) in pages.items() if old != new]
    assert not stale, f"run `bhraster docs benchmarks`: {stale} differ from docs/benchmarks/*.json"
    used = set()
    for old, _ in pages.values():
        used |= set(re.findall(r"<!-- begin bench ([\w-]+) -->", old))
    assert used == set(docs_benchmarks.SECTIONS)  # every generator has its place on a page
    assert main(["docs", "benchmarks", "--check"]) == 0


def _copy_docs(tmp_path: Path) -> Path:
    docs = tmp_path / "docs"
    (docs / "benchmarks").mkdir(parents=True)
    for p in DOCS.glob("*.md"):
        shutil.copy(p, docs / p.name)
    for p in (DOCS / "benchmarks").glob("*.json"):
        shutil.copy(p, docs / "benchmarks" / p.name)
    return docs


def test_a_changed_json_value_changes_the_page(tmp_path):
    """Negative control: one fps in the Table 3 JSON changed makes the page stale, `--check` says so
    (exit 1), and the rewrite puts the value into the table."""
    docs = _copy_docs(tmp_path)
    path = docs / "benchmarks" / "table3-cpu-lavapipe.json"
    d = json.loads(path.read_text())
    d["scenes"][0]["fps"] = 123.456
    path.write_text(json.dumps(d))
    assert main(["docs", "benchmarks", "--check", "--docs", str(docs)]) == 1
    assert "| 123.46 |" not in (docs / "benchmarks.md").read_text()  # --check writes nothing
    assert main(["docs", "benchmarks", "--docs", str(docs)]) == 0
    page = (docs / "benchmarks.md").read_text()
    assert f"| {d['scenes'][0]['scene']} | " in page and "| 123.46 |" in page
    assert main(["docs", "benchmarks", "--check", "--docs", str(docs)]) == 0
    assert not list(docs.glob(".*.tmp"))  # written atomically, nothing left beside it


def test_bad_markers_and_json_are_one_line_errors(tmp_path, capsys):
    bench = tmp_path / "benchmarks"
    bench.mkdir()
    with pytest.raises(InputError, match="unknown benchmark section 'nosuch'"):
        docs_benchmarks.render_page("<!-- begin bench nosuch -->\n<!-- end bench nosuch -->", bench)
    with pytest.raises(InputError, match="no matching end marker"):
        docs_benchmarks.render_page("<!-- begin bench fuzz -->\n", bench)
    with pytest.raises(InputError, match="cannot read"):
        docs_benchmarks.render_page("<!-- begin bench fuzz -->\n<!-- end bench fuzz -->", bench)
    (bench / "fuzz-cpu.json").write_text('{"loaders": [')
    with pytest.raises(InputError, match="not valid JSON"):
        docs_benchmarks.render_page("<!-- begin bench fuzz -->\n<!-- end bench fuzz -->", bench)
    (bench / "fuzz-cpu.json").write_text('{"loaders": []}')
    with pytest.raises(InputError, match="lacks what section 'fuzz' needs"):
        docs_benchmarks.render_page("<!-- begin bench fuzz -->\n<!-- end bench fuzz -->", bench)
    (tmp_path / "page.md").write_text("<!-- begin bench nosuch -->\n<!-- end bench nosuch -->\n")
    assert main(["docs", "benchmarks", "--docs", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("bhraster: error: page.md: unknown benchmark section")
