"""`bhraster docs`: the pdoc API reference builds without warnings, and every public class, function
and method of the public modules has a docstring."""

from __future__ import annotations

import importlib

import pytest

pytest.importorskip("pdoc", reason="pdoc not installed (pip install -e '.[test]')")
pytest.importorskip("jupyter_rfb", reason="jupyter_rfb not installed (bhraster.notebook is documented too)")


def test_api_reference_builds_clean(tmp_path):
    from bhraster.cli.main import main

    out = tmp_path / "api"
    assert main(["docs", "-o", str(out)]) == 0  # exit 1 on any pdoc warning
    pages = {p.relative_to(out).as_posix(): p.read_text() for p in out.rglob("*.html")}
    for name, symbol in (("scene", "Camera"), ("render", "Renderer"), ("physics", "solve"), ("tables", "get_tables"),
                         ("video", "render_video"), ("viewer", "ViewController"), ("notebook", "BlackHoleView")):
        assert symbol in pages[f"bhraster/{name}.html"], name
    assert "index.html" in pages and (out / "search.js").exists()
    assert main(["docs", "-o", str(out)]) == 0 and not list(tmp_path.glob(".api-*"))  # replaced, no leftovers


def test_public_api_has_docstrings():
    import pdoc.doc

    from bhraster.cli.docs import PUBLIC_MODULES

    missing = []
    for name in PUBLIC_MODULES:
        module = pdoc.doc.Module(importlib.import_module(name))
        assert module.docstring.strip(), name
        for m in module.members.values():
            if m.name.startswith("_") or not isinstance(m, (pdoc.doc.Function, pdoc.doc.Class)):
                continue
            if not m.docstring.strip():
                missing.append(m.fullname)
            if isinstance(m, pdoc.doc.Class) and m.taken_from[0].startswith("bhraster"):
                missing += [x.fullname for x in m.own_members if isinstance(x, pdoc.doc.Function)
                            and not x.name.startswith("_") and not x.docstring.strip()]
    assert not missing, f"public API without a docstring: {', '.join(missing)}"
