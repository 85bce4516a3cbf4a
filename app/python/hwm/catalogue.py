"""hwm-catalogue: marks a whole catalogue of meshes on a Dask cluster, and scans suspects against it.

    hwm-catalogue mark SOURCE --out DIR --keys KEYS.json [--scheduler ADDRESS | --workers N]
    hwm-catalogue extract SUSPECT... --ledger DIR/ledger.jsonl --keys KEYS.json [--report FILE.jsonl]

SOURCE is a folder (every mesh file under it) or a manifest, CSV or JSONL, with the columns `path` (relative
to the manifest), `key_id`, `payload` (the robust mark: hex digits, or text with `payload_kind` text) and
optionally `hc_text` and `fragile`. A manifest never holds a key: `key_id` names one in the key file
(--keys, or the file named by $HWM_CATALOGUE_KEYS: a JSON object {"id": "passphrase"} or lines id=passphrase)
or in the variable HWM_KEY_<ID>. Without a payload a model gets its catalogue id, the first 64 bits of the
SHA-256 of its relative path, so that a copy found later names the model.

Each model is marked on a worker (a LocalCluster of --workers processes by default, or the scheduler at
--scheduler), written atomically to the same relative path under --out, read back to check its marks, and
described by one line of the ledger (DIR/ledger.jsonl): input and output SHA-256, the marks and what
extraction read, the distortion (HD, MRMS, MSDM), the time, or the error. A model whose line the ledger
holds is skipped, so a run stopped by Ctrl+C or a crash resumes where it stopped; a worker also leaves each
model's line beside the outputs before the client appends it, so a model marked just before a crash is not
marked again. One model's failure is its line's error and never stops the run. See docs/catalogue.md.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import hashlib
import json
import os
import sys
import time
import uuid
from pathlib import Path
from typing import Iterable, Optional

MESH_SUFFIXES = (".obj", ".off", ".ply", ".stl", ".gltf", ".glb", ".obj.gz", ".off.gz", ".ply.gz")
RECORDS_DIR = ".hwm-catalogue"


# --- keys ---------------------------------------------------------------------------------------------------

def load_keys(path: Optional[str]) -> dict:
    """Key ids to passphrases from --keys, else from the file $HWM_CATALOGUE_KEYS names; HWM_KEY_<ID>
    variables add to (and override) them."""
    keys = {}
    path = path or os.environ.get("HWM_CATALOGUE_KEYS")
    if path:
        try:
            text = Path(path).read_text(encoding="utf-8")
        except OSError as e:
            raise SystemExit(f"hwm-catalogue: {path}: cannot read the key file ({e.strerror})")
        stripped = text.strip()
        if stripped.startswith("{"):
            try:
                keys = dict(json.loads(stripped))
            except (ValueError, TypeError) as e:
                raise SystemExit(f"hwm-catalogue: {path}: not a JSON object of key ids to passphrases ({e})")
            for k, v in keys.items():
                if not isinstance(v, str) or not v:
                    raise SystemExit(f"hwm-catalogue: {path}: the key of '{k}' must be a non-empty string, "
                                     f"not {json.dumps(v)}")
        else:
            for n, line in enumerate(text.splitlines(), 1):
                line = line.strip()
                if not line or line.startswith("#"):
                    continue
                if "=" not in line:
                    raise SystemExit(f"hwm-catalogue: {path}:{n}: expected id=passphrase")
                k, v = line.split("=", 1)
                if not v.strip():
                    raise SystemExit(f"hwm-catalogue: {path}:{n}: the key of '{k.strip()}' is empty")
                keys[k.strip()] = v.strip()
    for name, value in os.environ.items():
        if name.startswith("HWM_KEY_") and value:
            keys[name[len("HWM_KEY_"):].lower()] = value
    return keys


class Secret:
    """A passphrase on its way to a worker: Dask logs a failed task's arguments, and this prints as <key>."""

    __slots__ = ("value",)

    def __init__(self, value: str):
        self.value = value

    def __repr__(self) -> str:
        return "<key>"

    __str__ = __repr__

    def __reduce__(self):
        return (Secret, (self.value,))


def key_for(keys: dict, key_id: str) -> str:
    if key_id in keys:
        return keys[key_id]
    if key_id.lower() in keys:
        return keys[key_id.lower()]
    raise KeyError(f"no key for key id '{key_id}' (give it in --keys or as HWM_KEY_{key_id.upper()})")


# --- the catalogue --------------------------------------------------------------------------------------------

def catalogue_id(rel: str) -> str:
    """A model's 64-bit id: the first 16 hex digits of the SHA-256 of its relative path."""
    return hashlib.sha256(rel.encode("utf-8")).hexdigest()[:16]


def output_name(rel: str) -> str:
    """Where a model's output goes below --out: its own relative path, except that a compressed source is
    written uncompressed (a.obj.gz -> a.obj) and an STL, which hwm does not write, as PLY (a.stl -> a.ply)."""
    low = rel.lower()
    if low.endswith(".gz"):
        rel, low = rel[:-3], low[:-3]
    if low.endswith(".stl"):
        rel = rel[:-4] + ".ply"
    return rel


def is_mesh(p: Path) -> bool:
    name = p.name.lower()
    return p.is_file() and any(name.endswith(s) for s in MESH_SUFFIXES)


def truthy(v) -> bool:
    return str(v).strip().lower() in ("1", "true", "yes", "y", "on")


def read_manifest(path: Path, default_key_id: str, fragile: bool) -> list:
    rows = []
    try:
        if path.suffix.lower() == ".csv":
            with path.open(newline="", encoding="utf-8") as f:
                rows = list(csv.DictReader(f))
        else:
            with path.open(encoding="utf-8") as f:
                for n, line in enumerate(f, 1):
                    if line.strip():
                        try:
                            row = json.loads(line)
                        except ValueError as e:
                            raise SystemExit(f"hwm-catalogue: {path}:{n}: not a JSON line ({e})")
                        if not isinstance(row, dict):
                            raise SystemExit(f"hwm-catalogue: {path}:{n}: a manifest line is a JSON object")
                        rows.append(row)
    except OSError as e:
        raise SystemExit(f"hwm-catalogue: {path}: cannot read the manifest ({e.strerror})")
    except UnicodeDecodeError:
        raise SystemExit(f"hwm-catalogue: {path}: the manifest is not UTF-8 text")
    # Column names as written by hand: any case, spaces around.
    rows = [{str(k).strip().lower(): ("" if v is None else str(v)) for k, v in row.items() if k is not None}
            for row in rows]
    items = []
    for n, row in enumerate(rows, 1):
        if any(k in row for k in ("key", "keys", "passphrase", "secret", "password")):
            raise SystemExit(f"hwm-catalogue: {path}: row {n} holds a key in clear; a manifest names keys by key_id "
                             "and the keys live in the key file (--keys)")
        if not row.get("path"):
            raise SystemExit(f"hwm-catalogue: {path}: row {n} has no path")
        source = (path.parent / row["path"]).resolve()
        # A model is named by its path below the manifest's folder (./a.obj and a.obj are one model), or an
        # absolute path elsewhere without its root (/data/a.obj -> data/a.obj): its output goes there under --out.
        base = path.parent.resolve()
        rel = (source.relative_to(base) if base in source.parents else source.relative_to(source.anchor)).as_posix()
        items.append(dict(rel=rel, out_rel=output_name(rel), row=n, source=str(source),
                          key_id=str(row.get("key_id") or default_key_id),
                          payload=(row.get("payload") or None), payload_kind=str(row.get("payload_kind") or "hex"),
                          hc_text=row.get("hc_text") or None,
                          fragile=truthy(row["fragile"]) if row.get("fragile") not in (None, "") else fragile))
    return items


def scan_folder(root: Path, default_key_id: str, fragile: bool, out: Optional[Path]) -> list:
    items = []
    for p in sorted(root.rglob("*")):
        if out is not None and (p == out or out in p.parents):
            continue
        if RECORDS_DIR in p.parts or not is_mesh(p):
            continue
        rel = p.relative_to(root).as_posix()
        items.append(dict(rel=rel, out_rel=output_name(rel), source=str(p.resolve()), key_id=default_key_id, payload=None, payload_kind="hex",
                          hc_text=None, fragile=fragile))
    return items


def sha256_file(path: str) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def write_atomically(path: Path, text: str) -> None:
    """hwm's own atomic write (a temporary file in the folder, synced, renamed over `path`), folders made first."""
    from hwm import _hwm
    path.parent.mkdir(parents=True, exist_ok=True)
    _hwm.write_file_atomically(str(path), text)


def record_path(out: Path, rel: str) -> Path:
    return out / RECORDS_DIR / "records" / (hashlib.sha256(rel.encode("utf-8")).hexdigest() + ".json")


# --- the work of one model (on a worker) ----------------------------------------------------------------------

_threads_set = None


def _limit_threads(threads: int) -> None:
    global _threads_set
    if _threads_set != threads:
        import hwm
        hwm.set_threads(threads)
        _threads_set = threads


def mark_one(item: dict, key: Secret, out_dir: str, params: dict, run_id: str, threads: int = 1) -> dict:
    """Marks one model, checks what its output reads, and leaves its ledger line beside the outputs. Never
    raises: whatever goes wrong is the line's error."""
    t0 = time.perf_counter()
    out = Path(out_dir)
    target = out / item["out_rel"]
    rec = dict(path=item["rel"], source=item["source"], output=str(target), key_id=item["key_id"], run=run_id,
               status="error", error=None)
    try:
        _mark(item, key.value, target, params, rec, threads)
    except Exception as e:  # one model's failure is its line, never the run's
        rec["error"] = str(e) if type(e).__module__ == "hwm" else f"{type(e).__name__}: {e}"
        rec["error_type"] = type(e).__name__
    rec["time_s"] = round(time.perf_counter() - t0, 4)
    try:
        write_atomically(record_path(out, item["rel"]), json.dumps(rec, sort_keys=True))
    except Exception as e:  # the line still reaches the ledger through the client
        rec["record_error"] = str(e)
    return rec


def _mark(item: dict, key: str, target: Path, params: dict, rec: dict, threads: int) -> None:
    import hwm
    _limit_threads(threads)
    rec["input_sha256"] = sha256_file(item["source"])
    payload = str(item["payload"]) if item["payload"] not in (None, "") else catalogue_id(item["rel"])
    kind = item.get("payload_kind") or "hex"
    marks = dict(robust=payload if kind == "hex" else None, robust_text=payload if kind == "text" else None,
                 hc_text=item.get("hc_text"), fragile=bool(item.get("fragile")))
    target.parent.mkdir(parents=True, exist_ok=True)
    embedded = hwm.embed(item["source"], key=key, out=str(target), **marks, **params)
    report = embedded.report
    # The payload as the embedding read it (hex digits in lower case, no 0x): what extraction returns.
    payload = report["robust"]["text"] if kind == "text" else report["robust"]["bits"]
    rec["output_sha256"] = sha256_file(str(target))
    read = hwm.extract(str(target), key=key, **params)
    distortion = hwm.metrics(item["source"], str(target), no_msdm2=True)
    robust = read.get("robust", {})
    rec["marks"] = dict(
        robust=dict(payload=payload, kind=kind, edges=report.get("robust", {}).get("edges_used"),
                    read=robust.get("text") if kind == "text" else robust.get("bits"),
                    intact=bool(robust.get("intact")), false_positive_bound=robust.get("false_positive_bound")),
        levels=report.get("levels"))
    if marks["hc_text"]:
        hc = read.get("high_capacity", {})
        rec["marks"]["high_capacity"] = dict(bits=report.get("high_capacity", {}).get("used_bits"),
                                             intact=bool(hc.get("intact")))
    if marks["fragile"]:
        fr = read.get("fragile", {})
        rec["marks"]["fragile"] = dict(edges=report.get("fragile", {}).get("edges"),
                                       invalid_vertices=fr.get("invalid_vertices"))
    rec["distortion"] = dict(hd_relative=distortion["hd_relative"], mrms_relative=distortion["mrms_relative"],
                             msdm=distortion.get("msdm"), displacement_max=report["displacement"]["max"])
    intact = rec["marks"]["robust"]["intact"] and rec["marks"]["robust"]["read"] == payload
    if marks["hc_text"]:
        intact = intact and rec["marks"]["high_capacity"]["intact"]
    if marks["fragile"]:
        intact = intact and rec["marks"]["fragile"]["invalid_vertices"] == 0
    if intact:
        rec["status"] = "marked"
    else:
        rec["error"] = "the output does not read back its marks intact"


def scan_one(suspect: str, keys: dict, params: dict, threads: int = 1) -> list:
    """What each catalogue key (key id -> Secret) reads in one suspect: [readings that are intact, error]."""
    found = []
    try:
        import hwm
        _limit_threads(threads)
        for key_id, key in keys.items():
            x = hwm.extract(suspect, key=key.value, **params)
            r = x.get("robust", {})
            if r.get("intact"):
                found.append(dict(key_id=key_id, bits=r.get("bits"), text=r.get("text"),
                                  false_positive_bound=r.get("false_positive_bound"),
                                  high_capacity=x.get("high_capacity", {}).get("text"),
                                  fragile_invalid_vertices=x.get("fragile", {}).get("invalid_vertices")))
    except Exception as e:  # the file itself is the problem: every key would say the same
        return [found, str(e) if type(e).__module__ == "hwm" else f"{type(e).__name__}: {e}"]
    return [found, None]


# --- the ledger ---------------------------------------------------------------------------------------------

def read_ledger(path: Path) -> dict:
    held = {}
    if path.exists():
        with path.open(encoding="utf-8") as f:
            for line in f:
                line = line.strip()
                if not line:
                    continue
                try:
                    rec = json.loads(line)
                except ValueError:
                    continue  # a line cut by a crash: its model is marked again
                held[rec["path"]] = rec
    return held


class Ledger:
    def __init__(self, path: Path):
        self.path = path
        path.parent.mkdir(parents=True, exist_ok=True)
        self.held = read_ledger(path)
        self.f = path.open("a", encoding="utf-8")
        # A line cut by a crash stays a line of its own (skipped when read): the next one starts afresh.
        if path.stat().st_size > 0:
            with path.open("rb") as f:
                f.seek(-1, os.SEEK_END)
                if f.read(1) != b"\n":
                    self.f.write("\n")

    def compact(self) -> None:
        """Rewrites the ledger with one line per model, the last (after --retry-errors), atomically."""
        self.f.close()
        write_atomically(self.path, "".join(json.dumps(r, sort_keys=True) + "\n" for r in self.held.values()))
        self.f = self.path.open("a", encoding="utf-8")

    def append(self, rec: dict) -> None:
        self.f.write(json.dumps(rec, sort_keys=True) + "\n")
        self.f.flush()
        os.fsync(self.f.fileno())
        self.held[rec["path"]] = rec

    def close(self) -> None:
        self.f.close()


# --- the cluster ----------------------------------------------------------------------------------------------

def connect(args):
    from distributed import Client, LocalCluster
    if args.scheduler:
        try:
            return Client(args.scheduler, timeout=f"{args.connect_timeout}s"), None
        except (OSError, TimeoutError) as e:
            raise SystemExit(f"hwm-catalogue: --scheduler {args.scheduler}: cannot reach the scheduler ({e}); start "
                             "it with dask-scheduler (docs/catalogue.md), or leave --scheduler out for a local cluster")
    cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=40)
    return Client(cluster), cluster


@contextlib.contextmanager
def cluster_session(args, total: int, what: str):
    """The Dask client (and the local cluster it started) with a progress bar of `total` tasks: yields
    (client, tick), tick() counting one task done; closes all three however the block ends."""
    client, cluster = connect(args)
    bar = progress_bar(total, not args.quiet, what)
    try:
        yield client, (bar.update if bar else (lambda n=1: None))
    finally:
        if bar:
            bar.close()
        client.close()
        if cluster is not None:
            cluster.close()


def progress_bar(total: int, enabled: bool, what: str):
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, unit="model", desc=what, file=sys.stderr)


def parse_params(pairs: Iterable[str]) -> dict:
    params = {}
    for p in pairs or []:
        if "=" not in p:
            raise SystemExit(f"hwm-catalogue: --param {p}: expected NAME=VALUE (hwm.params() lists the names)")
        k, v = p.split("=", 1)
        params[k.strip().replace("-", "_")] = v.strip()
    return params


def check_params(params: dict) -> None:
    """Refuses a parameter the embedder would refuse, before any model is sent (hwm's own check, on a
    small mesh: a bad name or value is InvalidParameter before any work)."""
    import hwm
    tetra = ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    try:
        hwm.embed(tetra, key="parameter check", robust="00", **params)
    except hwm.InvalidParameter as e:
        raise SystemExit(f"hwm-catalogue: --param: {e}")
    except hwm.Error:
        pass  # the tetrahedron cannot be marked: the parameters themselves were accepted


def split_duplicates(items: list) -> tuple:
    """The rows that name a model already named (the same file, or the same output) are set aside with a
    message each: the first is marked, and the others do not race it for the same output."""
    first, unique, messages = {}, [], []
    for item in items:
        twin = first.get(item["rel"]) or first.get(item["out_rel"])
        if twin is not None:
            messages.append(f"{item['rel']}: named twice (rows {twin.get('row', '?')} and {item.get('row', '?')}); "
                            "only the first is marked")
            continue
        first[item["rel"]] = first[item["out_rel"]] = item
        unique.append(item)
    return unique, messages


def cmd_mark(args) -> int:
    from distributed import as_completed
    source = Path(args.source)
    out = Path(args.out).resolve()
    if not source.exists():
        raise SystemExit(f"hwm-catalogue: {source}: no such folder or manifest")
    if source.is_dir() and out == source.resolve():
        raise SystemExit(f"hwm-catalogue: --out {args.out} is the source folder: the outputs would replace the "
                         "models; choose another folder")
    items = (scan_folder(source.resolve(), args.key_id, args.fragile, out) if source.is_dir()
             else read_manifest(source, args.key_id, args.fragile))
    keys = load_keys(args.keys)
    params = parse_params(args.param)
    check_params(params)
    run_id = uuid.uuid4().hex[:12]
    ledger = Ledger(Path(args.ledger) if args.ledger else out / "ledger.jsonl")
    unique, duplicates = split_duplicates(items)
    # Lines a killed run's workers left beside the outputs but the client never appended.
    for item in unique:
        rp = record_path(out, item["rel"])
        if item["rel"] not in ledger.held and rp.exists():
            try:
                ledger.append(json.loads(rp.read_text(encoding="utf-8")))
            except ValueError:
                pass
    todo = [i for i in unique if i["rel"] not in ledger.held or
            (args.retry_errors and ledger.held[i["rel"]].get("status") != "marked")]
    retried = args.retry_errors and any(i["rel"] in ledger.held for i in todo)
    skipped = len(unique) - len(todo)
    print(f"hwm-catalogue: {len(unique)} models, {skipped} already in the ledger, {len(todo)} to mark (run {run_id})"
          + (f"; {len(duplicates)} rows name a model twice" if duplicates else ""), file=sys.stderr)
    for item in list(todo):
        try:
            item["key"] = Secret(key_for(keys, item["key_id"]))
        except KeyError as e:
            todo.remove(item)
            ledger.append(dict(path=item["rel"], source=item["source"], key_id=item["key_id"], run=run_id,
                               status="error", error=str(e).strip("'\""), error_type="KeyError"))
    status = None
    if todo:
        try:
            with cluster_session(args, len(todo), "marking") as (client, tick):
                futures = {client.submit(mark_one, item, item.pop("key"), str(out), params, run_id, 1, pure=False,
                                         key=f"mark-{uuid.uuid4().hex}"): item for item in todo}
                for f in as_completed(futures):
                    item = futures[f]
                    try:
                        rec = f.result()
                    except Exception as e:  # the worker died on this model (KilledWorker) or the task could not run
                        rec = dict(path=item["rel"], source=item["source"], key_id=item["key_id"], run=run_id,
                                   status="error", error=f"{type(e).__name__}: {e}", error_type=type(e).__name__)
                    ledger.append(rec)
                    tick()
        except KeyboardInterrupt:
            print("\nhwm-catalogue: interrupted; the ledger holds every model finished, rerun to resume",
                  file=sys.stderr)
            status = 130
    if retried and status is None:
        ledger.compact()
    ledger.close()
    for message in duplicates:
        print(f"hwm-catalogue: error: {message}", file=sys.stderr)
    return status if status is not None else summarize(ledger, unique, len(duplicates))


def summarize(ledger: Ledger, items: list, duplicates: int = 0) -> int:
    recs = [ledger.held[i["rel"]] for i in items if i["rel"] in ledger.held]
    marked = sum(1 for r in recs if r.get("status") == "marked")
    failed = len(recs) - marked
    print(f"hwm-catalogue: {marked} marked, {failed} failed" +
          (f" (their errors are in {ledger.path})" if failed else f"; the ledger is {ledger.path}") +
          (f"; {duplicates} duplicate row{'s' if duplicates > 1 else ''} not marked (above)" if duplicates else ""),
          file=sys.stderr)
    return 0 if failed == 0 and not duplicates else 1


def cmd_extract(args) -> int:
    from distributed import as_completed
    if not Path(args.ledger).is_file():
        raise SystemExit(f"hwm-catalogue: {args.ledger}: no such ledger (hwm-catalogue mark writes OUT/ledger.jsonl)")
    ledger = read_ledger(Path(args.ledger))
    keys_all = load_keys(args.keys)
    key_ids = sorted({r["key_id"] for r in ledger.values() if r.get("status") == "marked"})
    keys = {}
    for k in key_ids:
        try:
            keys[k] = Secret(key_for(keys_all, k))
        except KeyError as e:
            print(f"hwm-catalogue: warning: {str(e).strip(chr(39))}: its models cannot be found", file=sys.stderr)
    by_payload = {}
    for r in ledger.values():
        if r.get("status") == "marked":
            by_payload.setdefault((r["key_id"], r["marks"]["robust"]["read"]), []).append(r["path"])
    suspects = []
    for s in args.suspects:
        p = Path(s)
        suspects += [str(q) for q in sorted(p.rglob("*")) if is_mesh(q) and RECORDS_DIR not in q.parts] if p.is_dir() else [str(p)]
    params = parse_params(args.param)
    lines = []
    with cluster_session(args, len(suspects), "scanning") as (client, tick):
        futures = {client.submit(scan_one, s, keys, params, 1, pure=False, key=f"scan-{uuid.uuid4().hex}"): s
                   for s in suspects}
        for f in as_completed(futures):
            s = futures[f]
            try:
                found, error = f.result()
            except Exception as e:
                found, error = [], f"{type(e).__name__}: {e}"
            models = []
            for hit in found:
                read = hit["text"] if hit["text"] is not None else hit["bits"]
                models += [dict(path=m, key_id=hit["key_id"]) for m in by_payload.get((hit["key_id"], read), [])]
            lines.append(dict(suspect=s, found=bool(found), models=models, readings=found, keys_tried=len(keys),
                              error=error))
            tick()
    lines.sort(key=lambda r: r["suspect"])
    text = "".join(json.dumps(r, sort_keys=True) + "\n" for r in lines)
    if args.report:
        write_atomically(Path(args.report), text)
    else:
        sys.stdout.write(text)
    found = sum(1 for r in lines if r["found"])
    print(f"hwm-catalogue: {found} of {len(lines)} suspects carry a catalogue mark", file=sys.stderr)
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="hwm-catalogue", description="Mark a catalogue of meshes on a Dask cluster, "
                                 "or scan suspects against it (docs/catalogue.md).")
    sub = ap.add_subparsers(dest="command", required=True)

    def cluster_options(p):
        p.add_argument("--scheduler", help="a running Dask scheduler (tcp://HOST:8786); default: a local cluster")
        p.add_argument("--connect-timeout", type=float, default=30, metavar="S",
                       help="seconds to wait for --scheduler before giving up (default 30)")
        p.add_argument("--workers", type=int, default=max(1, os.cpu_count() or 1),
                       help="worker processes of the local cluster (default: one per core)")
        p.add_argument("--keys", help="key file: a JSON object {key_id: passphrase} or lines key_id=passphrase "
                       "(default: the file $HWM_CATALOGUE_KEYS names; HWM_KEY_<ID> variables add keys)")
        p.add_argument("--param", action="append", metavar="NAME=VALUE",
                       help="a watermark parameter for every model (hwm.params() lists them), repeatable")
        p.add_argument("--quiet", action="store_true", help="no progress bar")

    m = sub.add_parser("mark", help="mark every model of a folder or manifest")
    m.add_argument("source", help="a folder of meshes or a manifest (.csv or .jsonl: path, key_id, payload, ...)")
    m.add_argument("--out", required=True, help="where the marked models go (same relative paths)")
    m.add_argument("--ledger", help="the JSONL ledger (default: OUT/ledger.jsonl)")
    m.add_argument("--key-id", default="default", help="the key id of models the manifest does not give one")
    m.add_argument("--no-fragile", dest="fragile", action="store_false",
                   help="robust mark only (by default the fragile mark is embedded too)")
    m.add_argument("--retry-errors", action="store_true", help="mark again the models whose ledger line is an error")
    cluster_options(m)
    m.set_defaults(func=cmd_mark)

    x = sub.add_parser("extract", help="scan suspects for the catalogue's marks")
    x.add_argument("suspects", nargs="+", help="suspect files or folders")
    x.add_argument("--ledger", required=True, help="the catalogue's ledger")
    x.add_argument("--report", help="write the JSONL report here (default: stdout)")
    cluster_options(x)
    x.set_defaults(func=cmd_extract)

    args = ap.parse_args(argv)
    if args.workers < 1:
        ap.error("--workers must be 1 or more")
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
