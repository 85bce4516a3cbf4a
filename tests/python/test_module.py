"""The Python module against the command line: the same files bit for bit, the same reports, the same errors;
progress, cancel and the GIL."""

import threading
import time

import numpy as np
import pytest

import hwm
from conftest import BUNNY
from shapes import semiregular

KEY = "python suite key"
PAYLOAD = "c0ffee0123456789"


def without(report, *fields):
    return {k: v for k, v in report.items() if k not in fields}


@pytest.fixture(scope="module")
def marked(tmp_path_factory):
    d = tmp_path_factory.mktemp("marked")
    m = hwm.read_mesh(BUNNY)
    r = hwm.embed(m, key=KEY, robust=PAYLOAD, hc_text="owner: python suite", fragile=True)
    path = d / "marked.off"
    r.write(path)
    return m, r, path


def test_read_mesh_gives_numpy_arrays():
    m = hwm.read_mesh(BUNNY)
    assert m.vertices.dtype == np.float64 and m.vertices.shape == (16386, 3)
    assert m.faces.dtype == np.int64 and m.faces.shape == (32768, 3)
    assert m.colors is None and m.path == str(BUNNY)
    assert m.faces.min() == 0 and m.faces.max() == 16385


def test_write_read_round_trip_is_exact(tmp_path):
    v, f = semiregular(7)
    for name in ("a.off", "a.obj", "a.ply"):
        hwm.write_mesh(tmp_path / name, v, f)
        back = hwm.read_mesh(tmp_path / name)
        assert np.array_equal(back.vertices, v), name
        assert np.array_equal(back.faces, f), name
    hwm.write_mesh(tmp_path / "b.ply", v, f, binary=True)
    assert np.array_equal(hwm.read_mesh(tmp_path / "b.ply").vertices, v)
    colors = (np.arange(len(v) * 3) % 256).astype(np.uint8).reshape(-1, 3)
    hwm.write_mesh(tmp_path / "c.ply", v, f, colors=colors)
    assert np.array_equal(hwm.read_mesh(tmp_path / "c.ply").colors, colors)


def test_embed_from_numpy_writes_the_cli_file_bit_for_bit(cli, tmp_path, marked):
    _, r, path = marked
    report = cli("embed", BUNNY, tmp_path / "cli.off", "--key", KEY, "--robust", PAYLOAD, "--hc-text",
                 "owner: python suite", "--fragile", "--json")
    assert (tmp_path / "cli.off").read_bytes() == path.read_bytes()
    assert without(report, "time_ms", "input", "output") == without(r.report, "time_ms", "input", "output")
    assert r.report["output"] is None  # kept in memory only


def test_embed_parameters_and_precision_match_the_cli(cli, tmp_path):
    v, f = semiregular(3)
    hwm.write_mesh(tmp_path / "in.obj", v, f)
    r = hwm.embed(v, f, key=KEY, robust_text="(c) hwm", epsilon_rob=0.004, precision=9, fragile=True)
    r.write(tmp_path / "py.obj")
    cli("embed", tmp_path / "in.obj", tmp_path / "cli.obj", "--key", KEY, "--robust-text", "(c) hwm",
        "--epsilon-rob", "0.004", "--precision", "9", "--fragile")
    assert (tmp_path / "py.obj").read_bytes() == (tmp_path / "cli.obj").read_bytes()
    x = hwm.extract(tmp_path / "py.obj", key=KEY, epsilon_rob=0.004)
    assert x["robust"]["intact"] and x["robust"]["text"] == "(c) hwm"
    assert x["fragile"]["invalid_vertices"] == 0


def test_embed_out_path_equals_the_cli_output(cli, tmp_path):
    hwm.embed(BUNNY, key=KEY, robust=PAYLOAD, out=tmp_path / "py.off")
    cli("embed", BUNNY, tmp_path / "cli.off", "--key", KEY, "--robust", PAYLOAD)
    assert (tmp_path / "py.off").read_bytes() == (tmp_path / "cli.off").read_bytes()


def test_extract_and_verify_match_the_cli(cli, marked):
    _, r, path = marked
    x = hwm.extract(r.vertices, r.faces, key=KEY)
    c = cli("extract", path, "--key", KEY, "--json")
    assert without(x, "time_ms", "input") == without(c, "time_ms", "input")
    assert x["robust"]["bits"] == PAYLOAD and x["robust"]["intact"]
    assert x["high_capacity"]["text"] == "owner: python suite"
    v = hwm.verify(r.mesh, key=KEY)
    assert without(v, "input") == without(cli("verify", path, "--key", KEY, "--json"), "input")
    assert v["fragile"]["invalid_vertices"] == 0


def test_attack_metrics_info_params_match_the_cli(cli, tmp_path, marked):
    _, r, path = marked
    a = hwm.attack(path, noise=0.002, seed=5, out=tmp_path / "py.off")
    c = cli("attack", path, tmp_path / "cli.off", "--noise", "0.002", "--seed", "5", "--json")
    assert (tmp_path / "py.off").read_bytes() == (tmp_path / "cli.off").read_bytes()
    assert without(a.report, "output") == without(c, "output")
    assert np.array_equal(a.vertices, hwm.read_mesh(tmp_path / "cli.off").vertices)
    m = hwm.metrics(BUNNY, a.mesh, no_msdm2=True)
    mc = cli("metrics", BUNNY, tmp_path / "cli.off", "--no-msdm2", "--json")
    assert without(m, "time_ms", "b") == without(mc, "time_ms", "b")
    assert without(hwm.info(path), "path") == without(cli("info", path, "--json"), "path")
    assert hwm.params() == cli("params", "--json")
    # The fragile mark sees the noise, the robust mark survives it.
    assert hwm.verify(a.mesh, key=KEY)["fragile"]["invalid_vertices"] > 1000
    assert hwm.extract(a.mesh, key=KEY)["robust"]["intact"]


def test_informed_extraction_from_arrays(marked):
    _, r, _ = marked
    a = hwm.attack(r.mesh, simplify=0.5)
    assert a.report["connectivity_changed"] and len(a.vertices) < 16386
    x = hwm.extract(a.vertices, a.faces, key=KEY, reference=r.mesh)
    assert x["registration"]["matched"] and x["robust"]["intact"] and x["robust"]["bits"] == PAYLOAD


def test_remesh_gives_a_semiregular_mesh_that_marks(tmp_path):
    irregular = BUNNY.parent / "bunny_irregular.obj"
    rm = hwm.remesh(irregular, base_vertices=200, levels=3, normalize=True)
    assert rm.report["written"] and rm.vertices is not None
    r = hwm.embed(rm.mesh, key=KEY, robust=PAYLOAD)
    assert hwm.extract(r.mesh, key=KEY)["robust"]["intact"]


def test_errors_carry_the_cli_messages(tmp_path):
    v, f = semiregular(1)
    with pytest.raises(hwm.InvalidParameter, match="a key is required") as e:
        hwm.embed(v, f, robust=PAYLOAD)
    assert isinstance(e.value, ValueError) and isinstance(e.value, hwm.Error)
    with pytest.raises(hwm.InvalidParameter, match="epsilon") as e:
        hwm.embed(v, f, key=KEY, robust=PAYLOAD, epsilon_rob=-1)
    assert e.value.field == "epsilon_rob"
    with pytest.raises(hwm.InvalidParameter, match="--levels") as e:
        hwm.remesh(v, f, base_vertices=10, levels=9)
    assert e.value.field == "levels"
    with pytest.raises(hwm.InvalidParameter, match="no-such-option"):
        hwm.embed(v, f, key=KEY, robust=PAYLOAD, no_such_option=3)
    with pytest.raises(hwm.ParameterError, match="nothing to embed"):
        hwm.embed(v, f, key=KEY)
    with pytest.raises(hwm.MeshError, match="nowhere.off"):
        hwm.read_mesh(tmp_path / "nowhere.off")
    with pytest.raises(hwm.MeshError, match="nowhere.off"):
        hwm.extract(tmp_path / "nowhere.off", key=KEY)
    (tmp_path / "bad.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n")
    with pytest.raises(hwm.MeshError, match="bad.off"):
        hwm.info(tmp_path / "bad.off")
    with pytest.raises(hwm.ParameterError, match=r"vertices must be an \(n, 3\) array"):
        hwm.embed(v[:, :2], f, key=KEY, robust=PAYLOAD)
    with pytest.raises(hwm.MeshError, match="refers to vertex"):
        hwm.extract(v, f + len(v), key=KEY)
    with pytest.raises(hwm.MeshError, match="face 0 repeats vertex 0"):
        bad = f.copy()
        bad[0] = [0, 0, 1]
        hwm.verify(v, bad, key=KEY)
    irregular = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    tet = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    with pytest.raises(hwm.Error, match="semiregular|room"):
        hwm.embed(irregular, tet, key=KEY, robust=PAYLOAD)
    with pytest.raises(hwm.InvalidParameter, match="--noise"):
        hwm.attack(v, f, noise="abc")
    with pytest.raises(hwm.Error, match="refusing to overwrite"):
        hwm.embed(tmp_path / "bad.off", key=KEY, robust=PAYLOAD, out=tmp_path / "bad.off")
    with pytest.raises(TypeError):
        hwm.embed(v, key=KEY, robust=PAYLOAD)  # vertices without faces
    with pytest.raises(hwm.InvalidParameter, match="precision"):
        hwm.write_mesh(tmp_path / "x.off", v, f, precision=40)
    with pytest.raises(hwm.Error, match="unknown"):
        hwm.write_mesh(tmp_path / "x.xyz", v, f)
    assert not (tmp_path / "x.off").exists()
    with pytest.raises(hwm.MeshError, match="nowhere.off"):
        hwm.metrics(BUNNY, tmp_path / "nowhere.off")
    with pytest.raises(hwm.InvalidParameter, match="--sampling"):
        hwm.metrics((v, f), (v, f), sampling="everywhere")
    with pytest.raises(hwm.InvalidParameter, match="--base-vertices"):
        hwm.remesh(v, f, base_vertices="many")
    with pytest.raises(hwm.MeshError, match="bad.off"):
        hwm.normalize(tmp_path / "bad.off")
    with pytest.raises(hwm.MeshError, match="bad.off"):
        hwm.remesh(tmp_path / "bad.off")
    with pytest.raises(hwm.InvalidParameter, match="--max-vertices"):
        hwm.read_mesh(BUNNY, max_vertices=0)
    with pytest.raises(hwm.MeshError, match="over the limit of 100"):
        hwm.read_mesh(BUNNY, max_vertices=100)
    with pytest.raises(hwm.MeshError, match="<mesh>: 10242 vertices is over the limit of 100"):
        hwm.info(v, f, max_vertices=100)


def test_keys_never_appear_in_reports_or_errors(marked):
    _, r, _ = marked
    secret = "a secret passphrase 1234"
    e = hwm.embed(r.mesh, key=secret, robust=PAYLOAD)
    x = hwm.extract(e.mesh, key=secret)
    assert secret not in repr(e) and secret not in str(e.report) and secret not in str(x)
    try:
        hwm.embed(r.mesh, key=secret, robust="zz")
    except hwm.Error as err:
        assert secret not in str(err)


def test_progress_is_monotone_and_cancel_stops_the_work(marked):
    _, r, _ = marked
    suspect = hwm.attack(r.mesh, simplify=0.5)
    seen = []
    t0 = time.perf_counter()
    x = hwm.extract(suspect.mesh, key=KEY, reference=r.mesh, progress=lambda frac, phase: seen.append(frac))
    assert x["robust"]["intact"]
    assert len(seen) >= 2 and seen[-1] == 1.0
    assert all(a <= b + 1e-12 for a, b in zip(seen, seen[1:]))
    calls = []

    def stop(frac, phase):
        calls.append(frac)
        return False
    t0 = time.perf_counter()
    with pytest.raises(hwm.Cancelled):
        hwm.extract(suspect.mesh, key=KEY, reference=r.mesh, progress=stop)
    assert len(calls) == 1, "the callback is not called again once it asked to stop"
    cancelled_after = time.perf_counter() - t0
    assert cancelled_after < 0.8 * x["time_ms"] / 1000, f"cancelled after {cancelled_after:.2f} s of {x['time_ms'] / 1000:.2f}"


def test_a_failing_callback_stops_the_work_with_its_exception(marked):
    _, r, _ = marked

    def boom(frac, phase):
        raise RuntimeError("callback failed")
    with pytest.raises(RuntimeError, match="callback failed"):
        hwm.extract(hwm.attack(r.mesh, simplify=0.5).mesh, key=KEY, reference=r.mesh, progress=boom)


def test_the_gil_is_released_while_hwm_works():
    """A Python thread keeps running while another is inside hwm, and two calls overlap in time."""
    meshes = [semiregular(s, levels=4) for s in (21, 22)]
    spans = {}

    def work(i):
        v, f = meshes[i]
        t0 = time.perf_counter()
        for _ in range(6):
            hwm.embed(v, f, key=KEY, robust=PAYLOAD, fragile=True)
        spans[i] = (t0, time.perf_counter())
    ticks = []
    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    while any(t.is_alive() for t in threads):
        ticks.append(time.perf_counter())
        time.sleep(0.002)
    for t in threads:
        t.join()
    (a0, a1), (b0, b1) = spans[0], spans[1]
    overlap = min(a1, b1) - max(a0, b0)
    assert overlap > 0.5 * min(a1 - a0, b1 - b0), "the two calls ran one after the other"
    inside = [t for t in ticks if max(a0, b0) < t < min(a1, b1)]
    assert len(inside) > 10, "the main thread did not run while hwm worked"


def test_two_threads_embed_faster_than_one_after_the_other():
    """On 2 cores with hwm's own loops limited to one thread each, two threads marking two meshes take less
    time than the same two marks in sequence. ctest runs another test beside this one, which can take a core
    for a while (1.20x was seen so under the sanitizers; 1.25x to 1.77x alone, Release): the best of up to
    five tries must be faster at all. The speed-up itself is measured by bench/catalogue_throughput.py."""
    meshes = [semiregular(s, levels=4) for s in (31, 32)]
    hwm.set_threads(1)
    try:
        def mark(i):
            v, f = meshes[i]
            for _ in range(2):
                hwm.embed(v, f, key=KEY, robust=PAYLOAD, fragile=True)
        best = 0.0
        for _ in range(5):
            t0 = time.perf_counter()
            mark(0)
            mark(1)
            sequential = time.perf_counter() - t0
            threads = [threading.Thread(target=mark, args=(i,)) for i in range(2)]
            t0 = time.perf_counter()
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            parallel = time.perf_counter() - t0
            best = max(best, sequential / parallel)
            if best > 1.05:
                break
        assert best > 1.05, f"two threads: {best:.2f}x of one after the other"
    finally:
        hwm.set_threads(0)


def test_the_walkthrough_of_docs_python_md_runs(tmp_path):
    """examples/python_walkthrough.py, the walk-through of docs/python.md, runs as written and draws its plot."""
    import subprocess
    import sys
    from conftest import ROOT
    png = tmp_path / "plot.png"
    p = subprocess.run([sys.executable, str(ROOT / "examples" / "python_walkthrough.py"), str(png)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "after noise: (c) ACME intact" in p.stdout and "after decimation to 30%: (c) ACME intact" in p.stdout
    assert png.stat().st_size > 10000


def test_what_users_pass_by_mistake(tmp_path):
    v, f = semiregular(2)
    with pytest.raises(TypeError, match="key must be a str"):
        hwm.embed(v, f, key=b"secret", robust=PAYLOAD)
    with pytest.raises(TypeError, match="key must be a str"):
        hwm.embed(v, f, key=["secret"], robust=PAYLOAD)
    with pytest.raises(hwm.InvalidParameter, match="NUL"):
        hwm.embed(v, f, key="ab\0cd", robust=PAYLOAD)
    with pytest.raises(hwm.MeshError, match="face 0 refers to vertex 0.5"):
        hwm.info(v, f + 0.5)
    with pytest.raises(hwm.MeshError, match="refers to vertex 1.84467440737095"):
        hwm.info(v, f.astype(np.uint64) + np.uint64(2 ** 64 - 10242))
    with pytest.raises(hwm.ParameterError, match="colour 300 of vertex 0"):
        hwm.Mesh(v, f, np.full((len(v), 3), 300))
    m = hwm.Mesh(v, f)
    with pytest.raises(hwm.ParameterError, match="vertices must be an"):
        m.vertices = None
    with pytest.raises(hwm.MeshError, match="refers to vertex"):
        m.faces = f + len(v)
    hwm.write_mesh(tmp_path / "victim.off", v, f)
    before = (tmp_path / "victim.off").read_bytes()
    r = hwm.embed(tmp_path / "victim.off", key=KEY, robust=PAYLOAD)
    with pytest.raises(hwm.Error, match="refusing to overwrite the input file"):
        r.write(tmp_path / "victim.off")
    r2 = hwm.embed(hwm.read_mesh(tmp_path / "victim.off"), key=KEY, robust=PAYLOAD)
    with pytest.raises(hwm.Error, match="refusing to overwrite the input file"):
        r2.write(tmp_path / "victim.off")
    assert (tmp_path / "victim.off").read_bytes() == before
    assert "<memory>" not in hwm.normalize(v, f).report["text"]


def test_cancel_is_honoured_by_every_long_function(marked):
    """A callback that declines stops every command it was called in: Cancelled, even where the work ended
    before it saw the request (a call shorter than the 50 ms between callbacks never calls it)."""
    _, r, _ = marked
    called = {}
    for name, call in (("metrics", lambda cb: hwm.metrics(BUNNY, r.mesh, progress=cb)),
                       ("extract", lambda cb: hwm.extract(r.mesh, key=KEY, progress=cb)),
                       ("attack", lambda cb: hwm.attack(r.mesh, simplify=0.5, progress=cb))):
        calls = []

        def stop(frac, phase):
            if phase != "done":  # the last call, once the work has ended
                calls.append(phase)
            return False
        try:
            call(stop)
            raised = False
        except hwm.Cancelled:
            raised = True
        assert raised == bool(calls), name
        called[name] = calls
    assert called["metrics"], "metrics (about 0.2 s) never called back"
    seen = set()
    hwm.extract(hwm.attack(r.mesh, simplify=0.5).mesh, key=KEY, reference=r.mesh,
                progress=lambda f, phase: seen.add(phase))
    assert "registering and reading" in seen or "analysing the reference" in seen, seen
