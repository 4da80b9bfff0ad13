"""The documentation pages: the benchmark tables are what `bhraster docs benchmarks` generates from the
committed JSON, every relative link in README.md and docs/*.md reaches a file (and a heading), and the
pages and sources speak of what the program is, not of its development or of files outside the
repository."""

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


# ------------------------------------------------------------------------------------------------
# Links between the pages

_LINK = re.compile(r"\]\(([^)\s]+)\)")


def _anchor(heading: str) -> str:
    """GitHub's anchor of a Markdown heading: lower case, punctuation dropped, spaces -> '-'."""
    text = re.sub(r"[`*_]", "", heading.strip().lower())
    return re.sub(r"\s", "-", re.sub(r"[^\w\s-]", "", text))


def broken_links(page: Path) -> list[str]:
    """The relative links of the Markdown file `page` whose target file, or heading, does not exist."""
    bad = []
    text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)
    for target in _LINK.findall(text):
        if re.match(r"[a-z]+:", target):
            continue  # http(s), mailto: outside the check
        file, _, anchor = target.partition("#")
        dest = (page.parent / file).resolve() if file else page
        if not dest.exists():
            bad.append(target)
        elif anchor and dest.suffix == ".md":
            heads = {_anchor(h) for h in re.findall(r"^#+ (.+)$", dest.read_text(encoding="utf-8"), re.M)}
            if anchor not in heads:
                bad.append(target)
    return bad


def test_links_between_pages_resolve(tmp_path):
    pages = [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted(DOCS.glob("*.md"))]
    bad = {p.name: broken_links(p) for p in pages}
    assert not {k: v for k, v in bad.items() if v}
    # negative control: a missing file and a missing heading are both found
    probe = tmp_path / "probe.md"
    probe.write_text("# Here\n[a](nowhere.md) [b](probe.md#here) [c](probe.md#not-here) [d](#here)\n")
    assert broken_links(probe) == ["nowhere.md", "probe.md#not-here"]


# ------------------------------------------------------------------------------------------------
# The README's first scene: one scene written as TOML and as Python


def _readme_block(lang: str) -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text[text.index("## A first scene"):]
    return re.search(rf"```{lang}\n(.*?)```", section, re.S).group(1)


def test_readme_first_scene_is_the_same_in_toml_and_python(bh_renderer, tmp_path, monkeypatch):
    """The TOML block and the Python block of the README draw the same picture (at 96×54, test
    tables); negative control: the Python scene with another radius differs."""
    import numpy as np

    import bhraster.render
    from bhraster.scene.toml import load_scene

    (tmp_path / "first.toml").write_text(_readme_block("toml"))
    toml_scene, toml_camera = load_scene(tmp_path / "first.toml")
    made = []
    monkeypatch.setattr(bhraster.render, "render_to_png",
                        lambda scene, camera, path, **kw: made.append((scene, camera)))

    def python_scene(code):
        made.clear()
        exec(compile(code, "README.md", "exec"), {})
        (scene, camera), = made
        return scene, camera

    py_scene, py_camera = python_scene(_readme_block("python"))
    assert (py_camera.width, py_camera.height) == (toml_camera.width, toml_camera.height)
    small = dict(width=96, height=54)
    toml_image = bh_renderer.render(toml_scene, toml_camera.moved(**small))
    py_image = bh_renderer.render(py_scene, py_camera.moved(**small))
    assert (toml_image.max(axis=-1) > 0).mean() > 0.02  # the sphere's images are in the picture
    assert np.array_equal(toml_image, py_image)
    other_scene, other_camera = python_scene(_readme_block("python").replace("radius=2.5", "radius=2.2"))
    assert not np.array_equal(toml_image, bh_renderer.render(other_scene, other_camera.moved(**small)))


# ------------------------------------------------------------------------------------------------
# Wording: what the program is, never its history or files outside the repository

#: Phrases that only ever describe the project's development or point outside the repository.
HISTORY_OR_OUTSIDE = ("../shared", "BRIEF", "notes/", "pitfall", "issue 7", "at the last stop",
                      "this session", "used to ", "was tried", "previously", "no GPU was available")


def _sources():
    yield ROOT / "README.md"
    yield from sorted(DOCS.glob("*.md"))
    for folder, exts in ((ROOT / "src" / "bhraster", ("*.py", "*.wgsl", "*.md")),
                         (ROOT / "web" / "src", ("*.ts",)), (ROOT / "examples", ("*.py", "*.toml"))):
        for ext in exts:
            yield from sorted(folder.rglob(ext))


def test_no_history_or_outside_references():
    hits = []
    for path in _sources():
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            hits += [f"{path.relative_to(ROOT)}:{n}: {w!r}" for w in HISTORY_OR_OUTSIDE if w in line]
    assert not hits, "\n".join(hits)
    assert any(w in "see ../shared/BRIEF.md" for w in HISTORY_OR_OUTSIDE)  # the check can see one
