"""hwm-catalogue on a real Dask cluster: a catalogue of 43 models (the shared meshes, generated shapes in four
formats, and broken or unmarkable files) marked on a LocalCluster of 2 worker processes, scanned for copies,
killed and resumed, and marked again on a scheduler and workers started as separate processes."""

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import hwm
from conftest import BUNNY, SHARED
from shapes import semiregular

CATALOGUE = Path(os.environ.get("PYTHONPATH", "").split(os.pathsep)[0] or ".") / "hwm-catalogue"
KEYS = {"default": "catalogue key one", "studio": "catalogue key two"}


def catalogue_command():
    exe = CATALOGUE if CATALOGUE.exists() else Path(hwm.__file__).parents[1] / "hwm-catalogue"
    return ["/usr/bin/python3", str(exe)]


def run_catalogue(*args, timeout=900, env=None):
    p = subprocess.run(catalogue_command() + [str(a) for a in args], capture_output=True, text=True, timeout=timeout,
                       env={**os.environ, **(env or {})})
    return p


def ledger(path):
    return [json.loads(l) for l in Path(path).read_text().splitlines() if l.strip()]


@pytest.fixture(scope="module")
def catalogue(tmp_path_factory):
    """SRC/ with 37 markable models and 6 that are not; returns (src, valid, invalid relative paths, key file)."""
    src = tmp_path_factory.mktemp("catalogue") / "src"
    valid, invalid = [], []
    shared = [BUNNY] + [SHARED / "meshes" / "semiregular" / n for n in (
        "wtt_reg_bunny_6_18_66_258_1026_4098_16386.off", "wtt_dragon_500_2000_8000_32000.off",
        "neuralsubdiv_cartoon_elephant_001_subd2.obj", "ssp_bunny_random_subdiv_s3.obj")]
    for p in shared:
        if p.exists():
            (src / "shared").mkdir(parents=True, exist_ok=True)
            shutil.copy(p, src / "shared" / p.name)
            valid.append(f"shared/{p.name}")
    formats = [("off", {}), ("obj", {}), ("ply", {}), ("ply", {"binary": True})]
    for i in range(32):
        ext, opts = formats[i % 4]
        v, f = semiregular(100 + i, levels=2)
        rel = f"generated/g{i // 8}/shape_{i:02d}{'_bin' if opts else ''}.{ext}"
        (src / rel).parent.mkdir(parents=True, exist_ok=True)
        hwm.write_mesh(src / rel, v, f, **opts)
        valid.append(rel)
    bad = src / "broken"
    bad.mkdir()
    (bad / "garbage.off").write_text("this is not a mesh\n")
    (bad / "empty.obj").write_text("")
    (bad / "nan.off").write_text("OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n")
    # An edge with three faces.
    (bad / "nonmanifold.off").write_text("OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n")
    tet = "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"
    (bad / "not_semiregular.off").write_text(tet)
    invalid = [f"broken/{n}" for n in ("garbage.off", "empty.obj", "nan.off", "nonmanifold.off", "not_semiregular.off")]
    # A valid semiregular mesh whose coarsest levels are too small for the payload.
    tiny = SHARED / "meshes" / "semiregular" / "fixtures" / "wtt_tetra_4_10_34_130.off"
    if tiny.exists():
        shutil.copy(tiny, bad / tiny.name)
        invalid.append(f"broken/{tiny.name}")
    assert len(valid) + len(invalid) >= 40
    keys = src.parent / "keys.json"
    keys.write_text(json.dumps(KEYS))
    return src, valid, invalid, keys


@pytest.fixture(scope="module")
def marked(catalogue):
    src, valid, invalid, keys = catalogue
    out = src.parent / "out"
    p = run_catalogue("mark", src, "--out", out, "--keys", keys, "--workers", 2, "--quiet")
    return p, out


def test_every_valid_model_is_marked_and_reads_intact(catalogue, marked):
    src, valid, invalid, _ = catalogue
    p, out = marked
    assert p.returncode == 1, p.stderr  # some models failed: their lines say why
    lines = ledger(out / "ledger.jsonl")
    by_path = {r["path"]: r for r in lines}
    assert len(lines) == len(by_path) == len(valid) + len(invalid)
    for rel in valid:
        r = by_path[rel]
        assert r["status"] == "marked", (rel, r["error"])
        assert r["marks"]["robust"]["intact"] and r["marks"]["robust"]["read"] == r["marks"]["robust"]["payload"]
        assert r["marks"]["fragile"]["invalid_vertices"] == 0
        assert r["input_sha256"] != r["output_sha256"]
        assert r["distortion"]["mrms_relative"] < 0.01 and r["time_s"] > 0
        # Written atomically where the ledger says, and what it reads is the ledger's payload.
        x = hwm.extract(out / rel, key=KEYS["default"])
        assert x["robust"]["intact"] and x["robust"]["bits"] == r["marks"]["robust"]["payload"]
    for rel in invalid:
        r = by_path[rel]
        assert r["status"] == "error" and r["error"], rel
        assert Path(rel).name in r["error"] or "room" in r["error"], r["error"]
        assert not (out / rel).exists()
    assert "catalogue key" not in (out / "ledger.jsonl").read_text()  # keys never in the ledger


def test_a_second_run_marks_nothing(catalogue, marked):
    src, _, _, keys = catalogue
    _, out = marked
    before = (out / "ledger.jsonl").read_text()
    p = run_catalogue("mark", src, "--out", out, "--keys", keys, "--workers", 2, "--quiet")
    assert "0 to mark" in p.stderr, p.stderr
    assert (out / "ledger.jsonl").read_text() == before


def test_extract_finds_the_models_in_attacked_copies(catalogue, marked, tmp_path):
    src, valid, _, keys = catalogue
    _, out = marked
    sus = tmp_path / "suspects"
    sus.mkdir()
    picks = valid[5:8]
    hwm.attack(out / picks[0], noise=0.001, seed=2, out=sus / "noisy.off")
    hwm.attack(out / picks[1], reorder=True, similarity=True, seed=3, out=sus / "moved.ply")
    hwm.attack(out / picks[2], quantize=12, out=sus / "quantized.obj")
    shutil.copy(src / picks[0], sus / f"unmarked{Path(picks[0]).suffix}")
    report = tmp_path / "scan.jsonl"
    p = run_catalogue("extract", sus, "--ledger", out / "ledger.jsonl", "--keys", keys, "--workers", 2, "--quiet",
                      "--report", report)
    assert p.returncode == 0, p.stderr
    rows = {Path(r["suspect"]).stem: r for r in ledger(report)}
    for stem, rel in zip(("noisy", "moved", "quantized"), picks):
        assert rows[stem]["found"] and [m["path"] for m in rows[stem]["models"]] == [rel], rows[stem]
    assert not rows["unmarked"]["found"] and rows["unmarked"]["models"] == []


def test_a_killed_run_resumes_without_marking_a_model_twice(catalogue, tmp_path):
    src, valid, invalid, keys = catalogue
    out = tmp_path / "out"
    proc = subprocess.Popen(catalogue_command() + ["mark", str(src), "--out", str(out), "--keys", str(keys),
                                                   "--workers", "2", "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 600
    while time.time() < deadline:
        if (out / "ledger.jsonl").exists() and len(ledger(out / "ledger.jsonl")) >= 12:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # the client, its cluster and its workers, mid-run
    proc.wait()
    first = ledger(out / "ledger.jsonl")
    assert 12 <= len(first) < len(valid) + len(invalid)
    first_run = first[0]["run"]
    p = run_catalogue("mark", src, "--out", out, "--keys", keys, "--workers", 2, "--quiet")
    lines = ledger(out / "ledger.jsonl")
    paths = [r["path"] for r in lines]
    assert len(paths) == len(set(paths)) == len(valid) + len(invalid), "a model has two ledger lines"
    resumed = {r["path"] for r in lines if r["run"] != first_run}
    assert resumed and not resumed & {r["path"] for r in first}
    # Lines the killed workers left beside the outputs are taken, not marked again.
    records = list((out / ".hwm-catalogue" / "records").glob("*.json"))
    from_records = [json.loads(r.read_text()) for r in records]
    assert all(r["run"] == first_run for r in from_records if r["path"] in {x["path"] for x in first})
    assert {r["path"] for r in lines if r["status"] == "marked"} == set(valid)


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    """A scheduler and a worker process of 2 workers started as separate processes on the loopback address."""
    sched_file = tmp_path_factory.mktemp("scheduler") / "scheduler.json"
    procs = [subprocess.Popen(["/usr/bin/python3", "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", "0", "--no-dashboard", "--scheduler-file", str(sched_file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)]
    try:
        deadline = time.time() + 120
        while not sched_file.exists() and time.time() < deadline:
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        procs.append(subprocess.Popen(["/usr/bin/python3", "-m", "distributed.cli.dask_worker", address,
                                       "--nworkers", "2", "--nthreads", "1", "--no-dashboard"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
        from distributed import Client
        with Client(address, timeout=60) as c:
            c.wait_for_workers(2, timeout=120)
        yield address
    finally:
        for proc in procs:
            try:
                os.killpg(proc.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for proc in procs:
            proc.wait(timeout=30)


def test_the_same_run_on_a_scheduler_and_workers_started_apart(catalogue, marked, scheduler, tmp_path):
    """The whole catalogue again, on the separate processes: the same ledger, the same output bytes."""
    src, valid, invalid, keys = catalogue
    _, local_out = marked
    out = tmp_path / "out"
    p = run_catalogue("mark", src, "--out", out, "--keys", keys, "--scheduler", scheduler, "--quiet")
    assert p.returncode == 1, p.stderr
    local = {r["path"]: r for r in ledger(local_out / "ledger.jsonl")}
    remote = {r["path"]: r for r in ledger(out / "ledger.jsonl")}
    assert remote.keys() == local.keys()
    for path, r in remote.items():
        assert r["status"] == local[path]["status"], path
        assert r.get("output_sha256") == local[path].get("output_sha256"), path
        assert r["error"] == local[path]["error"]
    assert {p for p, r in remote.items() if r["status"] == "marked"} == set(valid)


def test_a_manifest_with_two_keys_on_the_scheduler(catalogue, scheduler, tmp_path):
    src, valid, _, keys = catalogue
    address = scheduler
    manifest = tmp_path / "manifest.csv"
    chosen = valid[4:14]
    with manifest.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["path", "key_id", "payload", "payload_kind", "fragile"])
        for i, rel in enumerate(chosen):
            w.writerow([str(src / rel), "studio" if i % 2 else "default", f"model {i}", "text", "0"])
    out = tmp_path / "out"
    p = run_catalogue("mark", manifest, "--out", out, "--scheduler", address, "--quiet",
                      env={"HWM_CATALOGUE_KEYS": str(keys)})
    assert p.returncode == 0, p.stderr
    lines = ledger(out / "ledger.jsonl")
    assert len(lines) == len(chosen)
    for r in lines:
        assert r["status"] == "marked" and r["marks"]["robust"]["kind"] == "text"
        i = int(r["marks"]["robust"]["read"].split()[1])
        assert r["key_id"] == ("studio" if i % 2 else "default")
        assert "fragile" not in r["marks"]
        assert Path(r["output"]).is_relative_to(out)
    # A manifest holding a key in clear is refused; a key given only as HWM_KEY_<ID> is used, and a key id
    # with no key is that model's error.
    bad = tmp_path / "bad.csv"
    bad.write_text(f"path,key\n{src / chosen[0]},secret\n")
    p = run_catalogue("mark", bad, "--out", tmp_path / "out2", "--scheduler", address, "--quiet")
    assert p.returncode != 0 and "key in clear" in p.stderr
    p = run_catalogue("mark", manifest, "--out", tmp_path / "out3", "--scheduler", address, "--quiet",
                      env={"HWM_KEY_DEFAULT": KEYS["default"]})
    lines = ledger(tmp_path / "out3" / "ledger.jsonl")
    assert {r["status"] for r in lines if r["key_id"] == "default"} == {"marked"}
    assert all("no key for key id 'studio'" in r["error"] for r in lines if r["key_id"] == "studio")


def write_stl(path, v, f):
    lines = ["solid generated"]
    for t in f:
        lines.append("facet normal 0 0 0\n outer loop")
        lines += [f"  vertex {v[i][0]!r} {v[i][1]!r} {v[i][2]!r}" for i in t]
        lines.append(" endloop\nendfacet")
    lines.append("endsolid generated\n")
    Path(path).write_text("\n".join(lines))


def test_a_manifest_of_what_users_write(tmp_path):
    """Payloads as users type them, a model named twice, sources hwm cannot write in their own format, and a
    ledger line cut by a crash."""
    import gzip
    src = tmp_path / "src"
    src.mkdir()
    names = []
    for i, ext in enumerate(("off", "obj", "ply", "off", "off")):
        v, f = semiregular(400 + i, levels=2)
        hwm.write_mesh(src / f"m{i}.{ext}", v, f)
        names.append(f"m{i}.{ext}")
    v, f = semiregular(410, levels=2)
    hwm.write_mesh(tmp_path / "plain.obj", v, f)
    (src / "packed.obj.gz").write_bytes(gzip.compress((tmp_path / "plain.obj").read_bytes()))
    write_stl(src / "printed.stl", *semiregular(411, levels=2))
    manifest = tmp_path / "manifest.jsonl"
    rows = [{"Path": "src/m0.off", "Key_ID": "default", "payload": "DEADBEEF"},
            {"path": "src/m1.obj", "payload": "0x1f"},
            {"path": "src/m2.ply", "payload": 1234},
            {"path": "./src/m0.off", "key_id": "studio", "payload": "00"},  # the same model again
            {"path": "src/m3.off", "payload": "(c) studio", "payload_kind": "text"},
            {"path": "src/packed.obj.gz"}, {"path": "src/printed.stl"}]
    manifest.write_text("".join(json.dumps(r) + "\n" for r in rows))
    keys = tmp_path / "keys.txt"
    keys.write_text("# the catalogue's keys\ndefault = one key\nstudio=another key\n")
    out = tmp_path / "out"
    p = run_catalogue("mark", manifest, "--out", out, "--keys", keys, "--workers", 1, "--quiet")
    assert p.returncode == 1 and "src/m0.off: named twice (rows 1 and 4); only the first is marked" in p.stderr, p.stderr
    assert "6 marked, 0 failed; the ledger is" in p.stderr and "1 duplicate row not marked (above)" in p.stderr
    lines = ledger(out / "ledger.jsonl")
    by = {r["path"]: r for r in lines}
    assert len(lines) == len(by) == 6
    assert all(r["status"] == "marked" for r in lines), [(r["path"], r["error"]) for r in lines]
    assert by["src/m0.off"]["marks"]["robust"]["payload"] == "deadbeef" and by["src/m0.off"]["key_id"] == "default"
    assert by["src/m1.obj"]["marks"]["robust"]["payload"] == "1f"
    assert by["src/m2.ply"]["marks"]["robust"]["payload"] == "1234"
    assert by["src/m3.off"]["marks"]["robust"]["read"] == "(c) studio"
    assert Path(by["src/packed.obj.gz"]["output"]) == out / "src" / "packed.obj"
    assert Path(by["src/printed.stl"]["output"]) == out / "src" / "printed.ply"
    assert hwm.extract(out / "src" / "printed.ply", key="one key")["robust"]["intact"]
    # A crash that cut the last line: the next run starts a line of its own and takes the model from its record.
    text = (out / "ledger.jsonl").read_text()
    cut = text.rstrip("\n").rsplit("\n", 1)
    (out / "ledger.jsonl").write_text(cut[0] + "\n" + cut[1][: len(cut[1]) // 2])
    p = run_catalogue("mark", manifest, "--out", out, "--keys", keys, "--workers", 1, "--quiet")
    assert "0 to mark" in p.stderr, p.stderr
    valid = {r["path"] for r in ledger_lines_that_parse(out / "ledger.jsonl")}
    assert valid == set(by)


def ledger_lines_that_parse(path):
    good = []
    for line in Path(path).read_text().splitlines():
        try:
            good.append(json.loads(line))
        except ValueError:
            pass
    return good


def test_what_is_refused_before_any_model_is_sent(catalogue, tmp_path):
    src, valid, _, keys = catalogue
    bad_keys = tmp_path / "keys.json"
    bad_keys.write_text('{"default": 5}')
    p = run_catalogue("mark", src, "--out", tmp_path / "o1", "--keys", bad_keys, "--quiet")
    assert p.returncode != 0 and "the key of 'default' must be a non-empty string, not 5" in p.stderr
    capital = tmp_path / "caps.csv"
    capital.write_text(f"path, Passphrase \n{src / valid[0]},hunter2\n")
    p = run_catalogue("mark", capital, "--out", tmp_path / "o2", "--keys", keys, "--quiet")
    assert p.returncode != 0 and "holds a key in clear" in p.stderr
    p = run_catalogue("mark", tmp_path / "missing.csv", "--out", tmp_path / "o3", "--keys", keys, "--quiet")
    assert p.returncode != 0 and "missing.csv: no such folder or manifest" in p.stderr
    p = run_catalogue("mark", src, "--out", src, "--keys", keys, "--quiet")
    assert p.returncode != 0 and "is the source folder" in p.stderr
    p = run_catalogue("mark", src, "--out", tmp_path / "o5", "--keys", keys, "--quiet", "--scheduler",
                      "tcp://127.0.0.1:9", "--connect-timeout", "2")
    assert p.returncode != 0 and "cannot reach the scheduler" in p.stderr and "Traceback" not in p.stderr, p.stderr
    p = run_catalogue("mark", src, "--out", tmp_path / "o4", "--keys", keys, "--param", "epsilon_rob=-1", "--quiet")
    assert p.returncode != 0 and "--param" in p.stderr and "epsilon" in p.stderr
    assert not (tmp_path / "o4" / "ledger.jsonl").exists() or not ledger(tmp_path / "o4" / "ledger.jsonl")


def test_a_task_never_fails_and_never_shows_its_key(tmp_path):
    """mark_one runs on a worker, where Dask logs a failed task's arguments: it returns a line whatever
    happens, and the key travels as a Secret that prints as <key>."""
    from hwm.catalogue import Secret, mark_one
    secret = Secret("do not print me")
    assert repr(secret) == str(secret) == "<key>" and "do not print me" not in repr([secret])
    v, f = semiregular(420, levels=2)
    hwm.write_mesh(tmp_path / "m.off", v, f)
    out = tmp_path / "out"
    out.mkdir()
    (out / ".hwm-catalogue").write_text("not a folder")  # the record cannot be written
    item = dict(rel="m.off", out_rel="m.off", source=str(tmp_path / "m.off"), key_id="default", payload=None,
                payload_kind="hex", hc_text=None, fragile=True)
    rec = mark_one(item, secret, str(out), {}, "run")
    assert rec["status"] == "marked" and "record_error" in rec
    rec = mark_one(dict(item, source=str(tmp_path / "missing.off")), secret, str(out), {}, "run")
    assert rec["status"] == "error" and "missing.off" in rec["error"]
