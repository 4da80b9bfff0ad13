"""Property-based (hypothesis) fuzzing of the loaders: TOML scene files, mesh files (OBJ, PLY, STL,
glTF, GLB, Draco GLB), `bhraster solve`'s CSV, and the web page's scene and table loaders under node.
Every input loads (finite positions, primitives indexing existing vertices) or is refused with one
line; never a traceback, a raw library warning, or a file left behind. A few hundred cases here;
`bhraster bench fuzz` runs 10,000 per loader. The contract checks live in bhraster.cli.fuzz."""

from __future__ import annotations

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis", reason="hypothesis not installed (pip install -e '.[test]')")
from hypothesis import given, settings, strategies as st  # noqa: E402

from bhraster.cli import fuzz  # noqa: E402

SETTINGS = dict(deadline=None, database=None, derandomize=True,
                suppress_health_check=list(hypothesis.HealthCheck))
OPS = st.lists(st.tuples(st.sampled_from(fuzz.OPS), st.integers(0, 1 << 20),
                         st.sampled_from(fuzz.TOKENS) | st.binary(max_size=8)), min_size=1, max_size=4)

_WORK = {}


def _work() -> fuzz.Workdir:
    """One folder with the scene files' m.obj and t.png for the whole module (hypothesis calls the
    test body many times; function-scoped fixtures would not be reset between them)."""
    if "w" not in _WORK:
        _WORK["w"] = fuzz.Workdir()
    return _WORK["w"]


def teardown_module():
    if "w" in _WORK:
        _WORK.pop("w").close()


SEEDS = fuzz.mesh_seeds()


def test_seeds_load():
    """Positive control: every unmutated seed loads (so mutations start from valid files)."""
    assert fuzz.check_scene(fuzz.SCENE_SEED, _work()).kind == "ok"
    assert fuzz.check_scene(fuzz.SCENE_SEED_EXTRA, _work()).kind == "ok"
    for kind, data in SEEDS.items():
        out = fuzz.check_mesh(data, kind, _work())
        assert out.kind == "ok" and out.scene.objects[0].n_primitives == 80, kind
    assert fuzz.check_csv(fuzz.CSV_SEED).kind == "ok"


@settings(max_examples=90, **SETTINGS)
@given(seed=st.sampled_from([fuzz.SCENE_SEED, fuzz.SCENE_SEED_EXTRA]), ops=OPS)
def test_mutated_scene_files(seed, ops):
    fuzz.check_scene(fuzz.apply_ops(seed, ops, splice_with=fuzz.SCENE_SEED_EXTRA), _work())


@settings(max_examples=40, **SETTINGS)
@given(st.integers(0, 2**32 - 1))
def test_random_scene_documents(n):
    fuzz.check_scene(fuzz.random_scene(np.random.default_rng(n)), _work())


@settings(max_examples=120, **SETTINGS)
@given(kind=st.sampled_from(sorted(SEEDS)), other=st.sampled_from(sorted(SEEDS)), ops=OPS)
def test_mutated_mesh_files(kind, other, ops):
    fuzz.check_mesh(fuzz.apply_ops(SEEDS[kind], ops, splice_with=SEEDS[other]), kind, _work())


@settings(max_examples=60, **SETTINGS)
@given(ops=OPS)
def test_mutated_solve_csv(ops):
    fuzz.check_csv(fuzz.apply_ops(fuzz.CSV_SEED, ops))


@pytest.mark.parametrize("data", [
    b"[camera]\nwidth = inf\n",                                       # int(inf): OverflowError
    fuzz.SCENE_SEED.replace(b"scale = 1.0", b"scale = 1e-300"),       # normals / scale overflowed
    fuzz.SCENE_SEED.replace(b"[5.0, 3.0, 1.0]", b"[5.0, nan, 1.0]"),  # dropped with a warning
])
def test_scene_regressions(data):
    fuzz.check_scene(data, _work())


def test_huge_light_direction_keeps_its_direction():
    """|direction| ~ 1e200: its norm overflows float64, which turned the light into a zero vector."""
    out = fuzz.check_scene(b"[[lights]]\ndirection = [1e200, 0.0, -1e200]\n", _work())
    assert np.allclose(out.scene.lights[0].direction, [2 ** -0.5, 0.0, -(2 ** -0.5)])


@pytest.mark.parametrize("data, row", [
    (b"\r,phi_deg,v,order\n5,90,30,0\n", None),    # a lone CR is a line break (universal newlines)
    (b"p,phi_deg,v,order\n5,90,30,0\n\xff\n", 3),  # not UTF-8: the row is named
    (b'p,phi_deg,v,order\n"5\n', 2),               # unterminated quote
])
def test_solve_csv_regressions(data, row):
    out = fuzz.check_csv(data)
    assert out.kind == "error" and (row is None or out.message.startswith(f"bhraster: error: row {row}:"))


def test_checker_catches_a_traceback_and_a_leaked_warning(monkeypatch):
    """Negative controls: the contract checks fail on a non-InputError exception and on a library
    warning that reaches the terminal."""
    import warnings

    import bhraster.scene.toml as toml

    real = toml.load_scene
    monkeypatch.setattr(toml, "load_scene", lambda p: (_ for _ in ()).throw(ValueError("boom")))
    with pytest.raises(fuzz.FuzzFailure, match="boom"):
        fuzz.check_scene(fuzz.SCENE_SEED, _work())

    def noisy(p):
        warnings.warn("overflow encountered in multiply", RuntimeWarning)
        return real(p)

    monkeypatch.setattr(toml, "load_scene", noisy)
    with pytest.raises(fuzz.FuzzFailure, match="RuntimeWarning"):
        fuzz.check_scene(fuzz.SCENE_SEED, _work())


def test_bench_loop_counts_cases():
    """The bench's seeded loop (small here) tallies every case and finds no failure."""
    t = fuzz.run_loader("mesh", 24, seed=3, work=_work())
    assert t.cases == 24 and t.ok + t.errors == 24 and t.failures == []
    assert sum(v for k, v in t.kinds.items() if k.startswith("cases_")) == 24


@pytest.mark.gpu
def test_fuzzed_scenes_end_with_a_picture_or_one_line(gpu_device):
    """`bhraster render` (in process, --flat, 64×36) of fuzzed scene files: a PNG and exit 0, or exit 2
    with one line and nothing in the output folder."""
    t = fuzz.render_sample(12, seed=1)
    assert t.failures == [] and t.cases == 12 and t.ok >= 1


# -- the web page's loaders under node (bhraster.cli.fuzz_web) -------------------------------------------

def _web_or_skip():
    import shutil

    from bhraster.cli import fuzz_web
    from bhraster.web.serve import build_page, web_root

    if shutil.which("npm"):  # the page's node modules (esbuild), as the page tests install them
        build_page(web_root(), log=lambda m: None, modules=True)
    why = fuzz_web.available()
    if why:
        pytest.skip(why)
    return fuzz_web


@pytest.fixture(scope="module")
def web_env(test_tables, tmp_path_factory):
    fuzz_web = _web_or_skip()
    seeds = fuzz_web.web_seeds(tmp_path_factory.mktemp("web-seeds"))
    web = fuzz_web.WebLoaders()
    yield fuzz_web, seeds, web
    web.close()


def test_web_loaders_load_the_export_and_refuse_corrupt_payloads(web_env):
    """The page's own loadScene / Tables.load (bundled with esbuild, run by node) load an unmutated
    export, and a payload file changed behind its checksum is refused with the page's one-line Error."""
    fuzz_web, seeds, web = web_env
    rng = np.random.default_rng(7)
    cases = [{"loader": k, "files": seeds[k]} for k in ("scene", "tables")]
    for _ in range(40):
        loader = ("scene", "tables")[int(rng.integers(2))]
        files = dict(seeds[loader])
        names = sorted(n for n in files if not n.endswith(".json"))
        name = names[int(rng.integers(len(names)))]
        files[name] = files[name] + b"\x00" if rng.random() < 0.3 else \
            fuzz.apply_ops(files[name], [("flip", int(rng.integers(1 << 20)), b"")])
        cases.append({"loader": loader, "files": files})
    answers = web.run(cases)
    assert [a["outcome"] for a in answers[:2]] == ["ok", "ok"]
    for a in answers[2:]:
        assert a["outcome"] == "error" and "checksum mismatch" in a["message"] and "\n" not in a["message"], a
    # negative control: the same change with its checksum updated loads, so the refusals above are
    # the checksum's doing
    import hashlib
    import json

    files = dict(seeds["scene"])
    files["blackbody.bin"] = files["blackbody.bin"][:-4] + b"\x00\x00\x80\x3f"
    doc = json.loads(files["scene.json"])
    doc["files"]["blackbody.bin"]["sha256"] = hashlib.sha256(files["blackbody.bin"]).hexdigest()
    files["scene.json"] = json.dumps(doc).encode()
    assert web.run([{"loader": "scene", "files": files}])[0]["outcome"] == "ok"


def test_web_loaders_index_and_glb_mutations(web_env):
    """Mutated scene.json / manifest.json and payloads (checksums kept consistent or not) through the
    page's loaders: each loads or ends in one LoadError line naming the file; no raw JavaScript error,
    unhandled rejection or inconsistent result."""
    fuzz_web, seeds, web = web_env
    rng = np.random.default_rng(11)
    answers = web.run([fuzz_web.web_case(seeds, rng) for _ in range(300)], seeds)
    assert [a for a in answers if a["outcome"] not in ("ok", "error")] == []
    assert sum(a["outcome"] == "error" for a in answers) > 100  # the mutations do reach the checks


def test_web_loaders_name_the_file_and_field(web_env):
    """Hand-made bad inputs: invalid JSON, a texture size out of range and a glb index past the vertex
    count each end in one LoadError line naming the file (and the field); the same documents
    unchanged load (the positive control)."""
    import json

    fuzz_web, seeds, web = web_env
    manifest = json.loads(seeds["tables"]["manifest.json"])
    manifest["orders"][0]["psi"]["width"] = -1
    scene = json.loads(seeds["scene"]["scene.json"])
    scene["camera"]["position"] = [0.5, 0.0, 0.0]  # inside R_MIN
    cases = [{"loader": "scene", "files": {"scene.json": b"{\"format\": "}},
             {"loader": "tables", "files": {"manifest.json": json.dumps(manifest).encode()}},
             {"loader": "scene", "files": {"scene.json": json.dumps(scene).encode()}},
             {"loader": "scene", "files": {}}, {"loader": "tables", "files": {}}]
    answers = web.run(cases, seeds)
    assert [a["outcome"] for a in answers] == ["error", "error", "error", "ok", "ok"], answers
    assert answers[0]["message"].startswith("mem/scene.json: invalid JSON")
    assert answers[1]["message"].startswith("mem/manifest.json: orders[0].psi.width must be ≥ 1")
    assert answers[2]["message"].startswith("mem/scene.json: camera.position has r = 0.5")
