"""hwm: hierarchical watermarking of semiregular meshes, from Python.

Every function runs the library exactly as the `hwm` command of the same name does: the same options
(keyword arguments, `epsilon_rob=0.01` for `--epsilon-rob 0.01`, `paper=True` for `--paper`), the same
checks and messages, and the same report (the dict `hwm COMMAND ... --json` prints). Meshes come in as a
path (any format the command line reads), a `hwm.Mesh`, or NumPy arrays `vertices` (n, 3) float64 and
`faces` (m, 3) int; meshes go out as NumPy arrays, and to files with `write_mesh` (atomically, in every
format the command line writes).

    import hwm
    m = hwm.read_mesh("assets/bunny_semiregular.off")
    marked = hwm.embed(m, key="my key", robust_text="(c) me", fragile=True)
    hwm.write_mesh("marked.off", marked.vertices, marked.faces)
    hwm.extract(marked.vertices, marked.faces, key="my key")["robust"]["text"]   # '(c) me'

The work runs with the GIL released (two threads mark two meshes at once), and every long function takes
`progress=callback`: `callback(fraction, phase)` is called about every 50 ms from the calling thread;
returning False stops the work, which then raises `hwm.Cancelled` (as Ctrl+C raises KeyboardInterrupt).
Bad input raises `hwm.InvalidParameter` (a ValueError: what the command line exits 2 for),
`hwm.MeshError`, `hwm.NotSemiregularError` or `hwm.ParameterError`, all `hwm.Error`, with the command
line's message. Keys are passed as `key="passphrase"` or `key_file=PATH` and never appear in a report or
an error. See docs/python.md.
"""

from __future__ import annotations

import json as _json
import os as _os
import warnings as _warnings
from typing import Any, Callable, Optional

from . import _hwm
from ._hwm import Mesh, Error, MeshError, NotSemiregularError, ParameterError, InvalidParameter, Cancelled

__all__ = [
    "Mesh", "Error", "MeshError", "NotSemiregularError", "ParameterError", "InvalidParameter", "Cancelled",
    "HwmWarning", "Result", "read_mesh", "write_mesh", "info", "normalize", "embed", "extract", "verify",
    "attack", "metrics", "remesh", "params", "set_threads",
]

for _cls in (Mesh, Error, MeshError, NotSemiregularError, ParameterError, InvalidParameter, Cancelled):
    _cls.__module__ = "hwm"  # they are hwm.Error, ..., wherever _hwm defines them

Progress = Optional[Callable[[float, str], Optional[bool]]]
_MEMORY = _hwm.memory_output()


class HwmWarning(UserWarning):
    """What `hwm` prints on stderr as a warning (a remesh target missed, a suspect that does not match)."""


class Result:
    """A mesh a command made (`vertices`, `faces`, `colors`; `mesh` as a hwm.Mesh) and its `report`, the
    dict `hwm COMMAND --json` prints. `vertices` is None where the command wrote nothing (a remesh that
    missed its targets)."""

    def __init__(self, output, report: dict, source: Optional[str] = None):
        self.report = report
        self.vertices, self.faces, self.colors = output if output is not None else (None, None, None)
        self._source = source  # the file the command read, which write() never replaces

    @property
    def mesh(self) -> Optional[Mesh]:
        return None if self.vertices is None else Mesh(self.vertices, self.faces, self.colors)

    def write(self, path, *, binary: bool = False, like: Optional[Mesh] = None) -> list:
        """Writes the mesh as the command would have written it: at the report's precision, atomically;
        with `like` (the mesh read from the input file), through that file when `path` has its format."""
        if self.vertices is None:
            raise Error("nothing to write: the command made no mesh (see report)")
        if self._source and _os.path.exists(path) and _os.path.samefile(path, self._source):
            raise Error(f"{_os.fspath(path)}: refusing to overwrite the input file; choose another output")
        precision = int(self.report.get("precision") or 0) if isinstance(self.report, dict) else 0
        return write_mesh(path, self.vertices, self.faces, colors=self.colors, precision=precision, binary=binary,
                          like=like)

    def __repr__(self) -> str:
        what = "no mesh" if self.vertices is None else f"{len(self.vertices)} vertices, {len(self.faces)} faces"
        return f"<hwm.Result {what}; report keys {sorted(self.report)}>"


def set_threads(threads: int) -> None:
    """Limits hwm's parallel loops (TBB) in this process to `threads` (0: every core). A process that marks
    one mesh per core, as a Dask worker does, sets 1."""
    _hwm.set_threads(int(threads))


def _value(v: Any) -> str:
    if isinstance(v, float):
        return repr(v)  # the shortest text that reads back as the same double
    if isinstance(v, (bytes, bytearray)):
        return v.hex()
    return _os.fspath(v) if isinstance(v, _os.PathLike) else str(v)


def _check_key(key) -> None:
    """A passphrase is text: bytes would be sent as their hex digits and a NUL would end it early, so both
    are refused rather than turned into another key."""
    if key is None:
        return
    if not isinstance(key, str):
        raise TypeError(f"key must be a str passphrase, not {type(key).__name__} (key_file=PATH reads a key file)")
    if "\0" in key:
        raise InvalidParameter("key: a passphrase cannot contain a NUL character")


def _options(options: dict) -> list:
    """Keyword arguments as command-line options: name_with_underscores=value -> --name-with-underscores=value,
    True -> the flag alone, False and None -> absent."""
    _check_key(options.get("key"))
    out = []
    for name, v in options.items():
        if v is None or v is False:
            continue
        flag = "--" + name.replace("_", "-")
        out.append(flag if v is True else f"{flag}={_value(v)}")
    return out


class _Inputs:
    """The meshes a command reads: paths stay paths (the command reads the file, keeping its look), meshes and
    arrays are handed over in memory under a name that errors use."""

    def __init__(self):
        self.meshes = {}
        self.first_file = None  # the file behind the first mesh (a path, or where a hwm.Mesh was read from)

    def add(self, mesh, faces=None, role: str = "mesh") -> str:
        if isinstance(mesh, (str, _os.PathLike)):
            if faces is not None:
                raise TypeError(f"{role}: give a path or arrays, not both")
            self.first_file = self.first_file or _os.fspath(mesh)
            return _os.fspath(mesh)
        colors = None
        if isinstance(mesh, Mesh):
            if faces is not None:
                raise TypeError(f"{role}: a hwm.Mesh carries its faces; do not pass faces too")
            vertices, faces, colors = mesh.vertices, mesh.faces, mesh.colors
            name = f"{mesh.path} (in memory)" if mesh.path else f"<{role}>"
            self.first_file = self.first_file or (mesh.path or None)
        elif isinstance(mesh, tuple) and faces is None and len(mesh) in (2, 3):
            vertices, faces = mesh[0], mesh[1]
            colors = mesh[2] if len(mesh) == 3 else None
            name = f"<{role}>"
        else:
            if faces is None:
                raise TypeError(f"{role}: vertices need their faces (an (m, 3) int array), or pass a hwm.Mesh or a path")
            vertices, name = mesh, f"<{role}>"
        while name in self.meshes:
            name = name + "'"
        self.meshes[name] = (vertices, faces, colors)
        return name


def _run(command: str, args: list, inputs: _Inputs, progress: Progress = None, as_json: bool = True):
    r = _hwm.run(command, args + (["--json"] if as_json else []), inputs.meshes, progress)
    for w in r["warnings"]:
        _warnings.warn(w, HwmWarning, stacklevel=3)
    report = _json.loads(r["printed"]) if as_json else {"text": r["printed"]}
    if isinstance(report, dict) and report.get("output") == _MEMORY:
        report["output"] = None
    return r, report


def read_mesh(path, *, triangulate: bool = False, max_vertices: Optional[int] = None, weld: bool = True,
              weld_tolerance: Optional[float] = None, primitive: Optional[int] = None) -> Mesh:
    """Reads a mesh file as every hwm command does (.obj .off .ply .stl .gltf .glb, .gz of the first three):
    validated, vertices at the same position welded (weld=False keeps them), polygons refused unless
    triangulate=True. The result keeps the file, so that write_mesh(..., like=mesh) carries its look."""
    opts = _options({"triangulate": triangulate, "max_vertices": max_vertices, "no_weld": not weld,
                     "weld_tolerance": weld_tolerance, "primitive": primitive})
    return _hwm.read(_os.fspath(path), opts)


def write_mesh(path, vertices, faces=None, *, colors=None, precision: int = 0, binary: bool = False,
               like: Optional[Mesh] = None) -> list:
    """Writes a mesh atomically by the extension of `path` (.obj .off .ply), as the commands
    write: precision significant digits (0: exact, the shortest text that reads back bit for bit), binary
    PLY with binary=True. `vertices` may be a hwm.Mesh. With like=a mesh read from a file, a file of the
    same format is written through that file (UVs, normals, materials kept) when the faces are its own.
    Returns the notes on what the output does not carry."""
    if isinstance(vertices, Mesh):
        if faces is None:
            faces = vertices.faces
        if colors is None:
            colors = vertices.colors
        vertices = vertices.vertices
    if faces is None:
        raise TypeError("write_mesh: faces are needed")
    return _hwm.write(_os.fspath(path), vertices, faces, colors, int(precision), bool(binary), like)


def info(mesh, faces=None, **options) -> dict:
    """What `hwm info FILE --json` reports: what was read, every problem, the levels of the analysis and
    the capacities, and what would make the mesh usable. Options: max_levels, triangulate, ..."""
    inputs = _Inputs()
    name = inputs.add(mesh, faces)
    return _run("info", [name] + _options(options), inputs)[1]


def normalize(mesh, faces=None, *, out=None, **options) -> Result:
    """`hwm normalize`: the bounding-box centre moved to the origin, the mesh scaled into the unit sphere."""
    inputs = _Inputs()
    name = inputs.add(mesh, faces)
    r, report = _run("normalize", [name, _os.fspath(out) if out else _MEMORY] + _options(options), inputs,
                     as_json=False)
    report["text"] = report["text"].replace("wrote " + _MEMORY, "normalized in memory")
    return Result(r["output"], report, inputs.first_file)


def embed(mesh, faces=None, *, key: Optional[str] = None, key_file=None, robust: Optional[str] = None,
          robust_text: Optional[str] = None, hc_text: Optional[str] = None, hc_file=None, fragile: bool = False,
          out=None, progress: Progress = None, **params) -> Result:
    """Embeds the marks (`hwm embed`): robust=HEX or robust_text=S (the robust mark's payload), hc_text=S or
    hc_file=PATH (the high-capacity mark), fragile=True (the fragile mark), with key="passphrase" or
    key_file=PATH. Parameters as keyword arguments (hwm.params() lists them: epsilon_rob, alpha, M, G,
    delta_theta, delta_r, max_levels, precision, paper=True, ...).

    Returns a Result: .vertices (the marked positions, float64 (n, 3)), .faces (unchanged), .report (the
    dict `hwm embed --json` prints: levels, capacity, each mark's edges and displacement). With out=PATH the
    marked mesh is also written there as `hwm embed IN OUT` writes it (for a path input of the same format,
    through the input file: UVs, normals, materials kept)."""
    inputs = _Inputs()
    name = inputs.add(mesh, faces)
    args = [name, _os.fspath(out) if out else _MEMORY] + _options(dict(
        key=key, key_file=key_file, robust=robust, robust_text=robust_text, hc_text=hc_text, hc_file=hc_file,
        fragile=fragile, **params))
    r, report = _run("embed", args, inputs, progress)
    return Result(r["output"], report, inputs.first_file)


def extract(mesh, faces=None, *, key: Optional[str] = None, key_file=None, reference=None,
            expect_robust: Optional[str] = None, progress: Progress = None, **params) -> dict:
    """Extracts every mark (`hwm extract --json`): the robust payload (bits, text, intact,
    false_positive_bound), the high-capacity text, the fragile verification. With reference=the owner's
    marked or original semiregular mesh (a path, hwm.Mesh or (vertices, faces)), the informed route reads a
    suspect of any connectivity (decimated, remeshed, cropped; docs/informed.md): the dict then has
    registration and robust. expect_robust=HEX adds the correlation and BER against that payload."""
    inputs = _Inputs()
    name = inputs.add(mesh, faces, "suspect" if reference is not None else "mesh")
    opts = dict(key=key, key_file=key_file, expect_robust=expect_robust, **params)
    if reference is not None:
        opts["reference"] = inputs.add(reference, role="reference")
    return _run("extract", [name] + _options(opts), inputs, progress)[1]


def verify(mesh, faces=None, *, key: Optional[str] = None, key_file=None, map=None, progress: Progress = None,
           **params) -> dict:
    """The fragile mark's authentication (`hwm verify --json`): valid and invalid vertices and edges, the
    invalid vertex ids, the steps used. map=PATH.ply also writes the authentication map (valid white,
    invalid red, structure lost blue)."""
    inputs = _Inputs()
    name = inputs.add(mesh, faces)
    return _run("verify", [name] + _options(dict(key=key, key_file=key_file, map=map, **params)), inputs,
                progress)[1]


def attack(mesh, faces=None, *, out=None, progress: Progress = None, **attacks) -> Result:
    """Applies attacks as `hwm attack` does, in its fixed order: reorder=True, similarity=True, noise=A,
    smooth=N (lambda_=L as --lambda), quantize=B (quantize_mode='bbox'), precision=N, crop=F, simplify=R,
    cluster=F, quadric=R, subdivide='loop', local_noise=A with center=V and radius=R, seed=S, ...
    Returns a Result: the attacked mesh and the report (connectivity_changed, region_vertices, ...)."""
    if "lambda_" in attacks:
        attacks["lambda"] = attacks.pop("lambda_")
    inputs = _Inputs()
    name = inputs.add(mesh, faces)
    r, report = _run("attack", [name, _os.fspath(out) if out else _MEMORY] + _options(attacks), inputs, progress)
    return Result(r["output"], report, inputs.first_file)


def metrics(a, b, *, progress: Progress = None, **options) -> dict:
    """Distortion of b against a (`hwm metrics A B --json`): Metro-style HD and MRMS (absolute and relative
    to the bounding-box diagonal), MSDM when they share connectivity, MSDM2 (no_msdm2=True skips it).
    a and b: paths, hwm.Mesh objects or (vertices, faces) tuples."""
    inputs = _Inputs()
    na, nb = inputs.add(a, role="a"), inputs.add(b, role="b")
    return _run("metrics", [na, nb] + _options(options), inputs, progress)[1]


def remesh(mesh, faces=None, *, base_vertices=200, levels: int = 4, out=None, progress: Progress = None,
           **options) -> Result:
    """Remeshes any 2-manifold triangle mesh into a semiregular one (`hwm remesh`): base_vertices=N or
    'auto', levels=J, normalize=True, strict=True, the targets (max_hd, max_rms in percent of the
    diagonal, min_angle, max_flipped). Returns a Result whose report is `hwm remesh --json`'s; where a
    target is missed an HwmWarning says what missed and the best state reached is returned (with strict=True,
    vertices is None instead)."""
    inputs = _Inputs()
    name = inputs.add(mesh, faces)
    args = [name, _os.fspath(out) if out else _MEMORY] + _options(dict(base_vertices=base_vertices, levels=levels,
                                                                       **options))
    r, report = _run("remesh", args, inputs, progress)
    return Result(r["output"], report, inputs.first_file)


def params() -> dict:
    """The parameter table (`hwm params --json`): every parameter's key, option, default, range and meaning."""
    return _run("params", [], _Inputs())[1]
