// _hwm, the compiled half of the Python module `hwm` (app/python/hwm/__init__.py is the other): the hwm
// subcommands run in-process on meshes given as NumPy arrays or files (cli/command_context.h), and the mesh
// reader and writer. Every command runs exactly as `hwm COMMAND ARGS...` would (same options, same checks,
// same --json), with the GIL released: the work runs on its own thread while the calling thread waits,
// waking every 50 ms to call the progress callback and to see Ctrl+C; a callback returning False, or a
// KeyboardInterrupt, stops the work through the Progress's stop token (hwm's Cancelled).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <tbb/global_control.h>

#include <chrono>
#include <sstream>
#include <cmath>
#include <cstring>
#include <exception>
#include <functional>
#include <future>
#include <map>
#include <optional>
#include <memory>
#include <stop_token>
#include <string>
#include <thread>
#include <vector>

#include "cli/args.h"
#include "cli/command_context.h"
#include "cli/commands.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/mesh_asset.h"
#include "io/mesh_io.h"

namespace py = pybind11;
using namespace hwm;

namespace {

using Vertices = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A mesh on the Python side: its arrays (which the user may change) and, when it was read from a file, that
// file as read (mesh_asset.h) and its surface as read, so that write_mesh(..., like=mesh) keeps the file's
// look (UVs, normals, materials) as `hwm` does for an output of the input's format.
struct PyMesh {
  py::array_t<double> vertices;
  py::array_t<std::int64_t> faces;
  py::object colors = py::none();
  std::string path;
  std::shared_ptr<const MeshAsset> asset;
  std::shared_ptr<const Mesh> surface;
};

py::array_t<double> vertices_array(const Mesh& m) {
  py::array_t<double> v({static_cast<py::ssize_t>(m.points.size()), py::ssize_t{3}});
  double* d = v.mutable_data();
  for (size_t i = 0; i < m.points.size(); ++i) d[3 * i] = m.points[i].x, d[3 * i + 1] = m.points[i].y, d[3 * i + 2] = m.points[i].z;
  return v;
}

py::array_t<std::int64_t> faces_array(const Mesh& m) {
  py::array_t<std::int64_t> f({static_cast<py::ssize_t>(m.faces.size()), py::ssize_t{3}});
  std::int64_t* d = f.mutable_data();
  for (size_t i = 0; i < m.faces.size(); ++i)
    for (int k = 0; k < 3; ++k) d[3 * i + k] = m.faces[i][k];
  return f;
}

py::object colors_array(const Mesh& m) {
  if (m.colors.empty()) return py::none();
  py::array_t<std::uint8_t> c({static_cast<py::ssize_t>(m.colors.size()), py::ssize_t{3}});
  std::memcpy(c.mutable_data(), m.colors.data(), m.colors.size() * 3);
  return c;
}

PyMesh to_py(const Mesh& m) {
  PyMesh p;
  p.vertices = vertices_array(m);
  p.faces = faces_array(m);
  p.colors = colors_array(m);
  return p;
}

// An (rows, 3) array of numbers as doubles (any dtype NumPy converts; a non-numeric array or another shape is
// refused, naming `what`).
Vertices rows_of_three(const py::handle& a, const std::string& name, const char* what, const char* expected) {
  if (a.is_none()) throw ParameterError(name + ": " + what + " must be " + expected + ", not None");
  Vertices v;
  try {
    v = Vertices::ensure(a);
  } catch (const py::error_already_set&) {
  }
  if (!v) {
    PyErr_Clear();
    throw ParameterError(name + ": " + what + " must be " + expected);
  }
  if (v.ndim() != 2 || v.shape(1) != 3) throw ParameterError(name + ": " + what + " must be " + expected);
  return v;
}

// Whole numbers in [0, limit) (face indices, colour channels): every value is checked through its double,
// so that a fraction, a negative or an unsigned 2^63 is refused instead of wrapped. Returns the index of the
// first bad value, or -1.
py::ssize_t first_bad_integer(const Vertices& a, double limit) {
  const double* d = a.data();
  for (py::ssize_t i = 0; i < a.size(); ++i)
    if (!(d[i] >= 0 && d[i] < limit && d[i] == std::floor(d[i]))) return i;
  return -1;
}

std::string number_text(double x) {
  std::ostringstream o;
  o.precision(17);
  o << x;
  return o.str();
}

// The arrays as a Mesh; `name` is what errors call it. Shapes and index ranges are checked here, the rest
// by the command (validate_mesh).
Mesh from_arrays(const py::handle& vertices, const py::handle& faces, const py::handle& colors, const std::string& name) {
  const Vertices v = rows_of_three(vertices, name, "vertices", "an (n, 3) array of numbers");
  const Vertices f = rows_of_three(faces, name, "faces", "an (m, 3) array of vertex indices");
  Mesh m;
  m.points.resize(v.shape(0));
  const double* vd = v.data();
  for (size_t i = 0; i < m.points.size(); ++i) m.points[i] = Vec3(vd[3 * i], vd[3 * i + 1], vd[3 * i + 2]);
  const auto n = static_cast<double>(m.points.size());
  if (const py::ssize_t bad = first_bad_integer(f, n); bad >= 0)
    throw MeshError(name + ": face " + std::to_string(bad / 3) + " refers to vertex " + number_text(f.data()[bad]) +
                    ", which is not one of the " + std::to_string(m.points.size()) + " vertices (0 to " +
                    std::to_string(m.points.size() - 1) + ")");
  m.faces.resize(f.shape(0));
  const double* fd = f.data();
  for (size_t i = 0; i < m.faces.size(); ++i)
    for (int k = 0; k < 3; ++k) m.faces[i][k] = static_cast<int>(fd[3 * i + k]);
  if (!colors.is_none()) {
    const Vertices c = rows_of_three(colors, name, "colors", "an (n, 3) array of bytes, one row per vertex");
    if (c.shape(0) != v.shape(0)) throw ParameterError(name + ": colors must have one row per vertex");
    if (const py::ssize_t bad = first_bad_integer(c, 256); bad >= 0)
      throw ParameterError(name + ": colour " + number_text(c.data()[bad]) + " of vertex " + std::to_string(bad / 3) +
                           " is not a whole number from 0 to 255");
    m.colors.resize(c.shape(0));
    for (size_t i = 0; i < m.colors.size(); ++i)
      for (int k = 0; k < 3; ++k) m.colors[i][k] = static_cast<std::uint8_t>(c.data()[3 * i + k]);
  }
  return m;
}

// argv for `tokens` (which must outlive it), as main() receives it.
std::vector<char*> argv_of(std::vector<std::string>& tokens) {
  std::vector<char*> argv;
  for (std::string& t : tokens) argv.push_back(t.data());
  argv.push_back(nullptr);
  return argv;
}

int dispatch(const std::string& command, int argc, char** argv) {
  using namespace hwm::cli;
  static const std::map<std::string, int (*)(int, char**)> commands = {
      {"info", cmd_info},       {"normalize", cmd_normalize}, {"embed", cmd_embed},     {"extract", cmd_extract},
      {"verify", cmd_verify},   {"attack", cmd_attack},       {"metrics", cmd_metrics}, {"remesh", cmd_remesh},
      {"params", cmd_params},   {"fp-trial", cmd_fp_trial},   {"stress-shapes", cmd_stress_shapes}};
  const auto it = commands.find(command);
  if (it == commands.end()) throw InvalidParameter("unknown command '" + command + "'");
  return it->second(argc, argv);
}

// Runs `work` on its own thread with the GIL released; the calling thread wakes every 50 ms to call
// `progress(fraction, phase)` and to see signals, and stops the work when either asks.
template <class Work>
void run_released(Work&& work, const py::object& progress_cb, Progress& progress, std::stop_source& stop) {
  std::exception_ptr failure;
  std::promise<void> done;
  std::future<void> finished = done.get_future();
  std::thread worker([&] {
    try {
      work();
    } catch (...) {
      failure = std::current_exception();
    }
    done.set_value();
  });
  bool interrupted = false, declined = false;
  std::optional<py::error_already_set> callback_error;
  for (;;) {
    bool ready;
    {
      py::gil_scoped_release release;
      ready = finished.wait_for(std::chrono::milliseconds(50)) == std::future_status::ready;
    }
    if (ready) break;
    if (stop.stop_requested()) continue;
    if (PyErr_CheckSignals() != 0) {
      interrupted = true;  // KeyboardInterrupt (or another signal handler's exception) is pending
      stop.request_stop();
      continue;
    }
    if (!progress_cb.is_none()) {
      try {
        const py::object r = progress_cb(progress.fraction(), std::string(progress.phase_name()));
        if (!r.is_none() && !r.cast<bool>()) {
          declined = true;
          stop.request_stop();
        }
      } catch (py::error_already_set& e) {
        callback_error.emplace(std::move(e));
        stop.request_stop();
      }
    }
  }
  worker.join();
  if (interrupted) throw py::error_already_set();
  if (callback_error) throw std::move(*callback_error);
  if (failure) std::rethrow_exception(failure);
  // Asked to stop, the work raises Cancelled, also when it ended before it saw the request.
  if (declined) throw Cancelled();
  if (!progress_cb.is_none()) progress_cb(1.0, std::string("done"));
}

// run(command, args, inputs, progress): `hwm COMMAND ARGS...` in-process. `inputs` maps the names used in
// ARGS to (vertices, faces, colors or None). Returns {"status", "printed", "warnings", "output"}, where
// output is the mesh the command made as (vertices, faces, colors) or None.
py::dict run(const std::string& command, const std::vector<std::string>& args, const py::dict& inputs,
             const py::object& progress_cb) {
  cli::CommandContext context;
  for (const auto& [name, value] : inputs) {
    const std::string n = py::cast<std::string>(name);
    const py::tuple t = py::cast<py::tuple>(value);
    if (t.size() != 3) throw ParameterError(n + ": an input is (vertices, faces, colors or None)");
    context.inputs[n] = std::make_shared<const Mesh>(from_arrays(t[0], t[1], t[2], n));
  }
  std::vector<std::string> tokens = {"hwm", command};
  tokens.insert(tokens.end(), args.begin(), args.end());
  std::stop_source stop;
  Progress progress(stop.get_token());
  context.progress = &progress;
  int status = 0;
  run_released(
      [&] {
        std::vector<char*> argv = argv_of(tokens);
        cli::ScopedCommandContext scope(context);
        status = dispatch(command, static_cast<int>(tokens.size()), argv.data());
      },
      progress_cb, progress, stop);
  py::dict result;
  result["status"] = status;
  result["printed"] = context.printed;
  result["warnings"] = context.warnings;
  if (context.output) {
    const PyMesh m = to_py(*context.output);
    result["output"] = py::make_tuple(m.vertices, m.faces, m.colors);
  } else {
    result["output"] = py::none();
  }
  return result;
}

// The read options as the command line takes them (--triangulate, --max-vertices, --no-weld, ...).
ReadOptions read_options_of(const std::vector<std::string>& options) {
  std::vector<std::string> tokens = {"hwm", "read"};
  tokens.insert(tokens.end(), options.begin(), options.end());
  std::vector<char*> argv = argv_of(tokens);
  cli::Args a(static_cast<int>(tokens.size()), argv.data(), 2, {"triangulate"});
  ReadOptions ro = cli::read_options(a);
  a.finish();
  return ro;
}

PyMesh py_read(const std::string& path, const std::vector<std::string>& options) {
  const ReadOptions ro = read_options_of(options);
  auto asset = std::make_shared<MeshAsset>();
  auto surface = std::make_shared<Mesh>();
  {
    py::gil_scoped_release release;
    *surface = read_asset(path, ro, *asset);
  }
  PyMesh m = to_py(*surface);
  m.path = path;
  m.asset = std::move(asset);
  m.surface = std::move(surface);
  return m;
}

// write(path, vertices, faces, colors, precision, binary, like): atomically, as the commands write; with
// `like` (a mesh read from a file), through that file when the faces are its own and `path` has its format.
py::list py_write(const std::string& path, const py::handle& vertices, const py::handle& faces, const py::handle& colors,
               int precision, bool binary, const std::optional<PyMesh>& like) {
  if (precision < 0 || precision > 17) throw InvalidParameter("precision must be between 1 and 17 (0: exact)");
  const Mesh mesh = from_arrays(vertices, faces, colors, path);
  WriteOptions wo;
  wo.precision = precision;
  wo.binary = binary;
  std::vector<std::string> notes;
  {
    py::gil_scoped_release release;
    if (like && like->asset && like->surface) {
      if (same_file(path, like->path)) throw Error(path + ": refusing to overwrite the input file; choose another output");
      write_version(like->asset.get(), *like->surface, mesh, path, wo, &notes);
    } else {
      write_mesh(mesh, path, wo);
    }
  }
  return py::cast(notes);
}

}  // namespace

PYBIND11_MODULE(_hwm, m) {
  m.doc() = "The compiled core of the hwm module: use `import hwm` (its functions wrap these).";
  auto base = py::register_exception<Error>(m, "Error", PyExc_RuntimeError);
  auto mesh_error = py::register_exception<MeshError>(m, "MeshError", base.ptr());
  py::register_exception<NotSemiregularError>(m, "NotSemiregularError", mesh_error.ptr());
  auto parameter = py::register_exception<ParameterError>(m, "ParameterError", base.ptr());
  // The caller's mistake, as a ValueError is in Python (the command line exits 2 for it).
  // Its `field` attribute is the path of what was refused ("epsilon_rob", "remesh.levels"), "" where unknown.
  static py::exception<InvalidParameter> invalid(m, "InvalidParameter", py::make_tuple(parameter, py::handle(PyExc_ValueError)));
  invalid.attr("field") = "";
  py::register_exception<Cancelled>(m, "Cancelled", base.ptr());
  py::register_exception_translator([](std::exception_ptr p) {  // tried before the ones above
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidParameter& e) {
      py::object error = py::handle(invalid.ptr())(e.what());  // an instance (invalid() would raise it)
      error.attr("field") = e.field();
      PyErr_SetObject(invalid.ptr(), error.ptr());
    }
  });

  py::class_<PyMesh>(m, "Mesh", "A triangle mesh: vertices (n, 3) float64, faces (m, 3) int64, colors (n, 3) uint8 or None.")
      .def(py::init([](const py::handle& v, const py::handle& f, const py::object& c) {
             PyMesh p = to_py(from_arrays(v, f, c, "<array>"));
             return p;
           }),
           py::arg("vertices"), py::arg("faces"), py::arg("colors") = py::none())
      .def_property(
          "vertices", [](const PyMesh& p) { return p.vertices; },
          [](PyMesh& p, const py::handle& v) {
            p.vertices = rows_of_three(v, "Mesh", "vertices", "an (n, 3) array of numbers");
          },
          "(n, 3) float64 vertex positions")
      .def_property(
          "faces", [](const PyMesh& p) { return p.faces; },
          [](PyMesh& p, const py::handle& f) {
            p.faces = faces_array(from_arrays(p.vertices, f, py::none(), "Mesh"));
          },
          "(m, 3) int64 vertex indices, counter-clockwise")
      .def_property(
          "colors", [](const PyMesh& p) { return p.colors; },
          [](PyMesh& p, const py::object& c) {
            p.colors = c.is_none() ? py::none() : colors_array(from_arrays(p.vertices, p.faces, c, "Mesh"));
          },
          "(n, 3) uint8 vertex colours, or None")
      .def_readonly("path", &PyMesh::path, "the file it was read from ('' for a mesh made in memory)")
      .def_property_readonly("num_vertices", [](const PyMesh& p) { return p.vertices.shape(0); })
      .def_property_readonly("num_faces", [](const PyMesh& p) { return p.faces.shape(0); })
      .def("__repr__", [](const PyMesh& p) {
        return "<hwm.Mesh " + std::to_string(p.vertices.shape(0)) + " vertices, " + std::to_string(p.faces.shape(0)) +
               " faces" + (p.path.empty() ? std::string() : " from " + p.path) + ">";
      });

  m.def("run", &run, py::arg("command"), py::arg("args"), py::arg("inputs"), py::arg("progress") = py::none());
  m.def("read", &py_read, py::arg("path"), py::arg("options"));
  m.def("write", &py_write, py::arg("path"), py::arg("vertices"), py::arg("faces"), py::arg("colors"), py::arg("precision"),
        py::arg("binary"), py::arg("like"));
  m.def("memory_output", [] { return std::string(cli::kMemoryOutput); });
  m.def("write_file_atomically", [](const std::string& path, const std::string& content) {
    py::gil_scoped_release release;
    write_file_atomically(path, content);
  }, py::arg("path"), py::arg("content"));
  m.def("set_threads", [](int n) {
    // hwm's parallel loops run on TBB: a process that runs one mesh per core (a Dask worker) limits them.
    static std::unique_ptr<tbb::global_control> control;
    control.reset();
    if (n > 0) control = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, n);
  }, py::arg("threads"));
}
