// The hwm subcommands. Each returns the process exit status; errors are thrown as hwm::Error and
// reported by main() with a non-zero exit. They read, write and print through cli/command_context.h, so that
// the Python module (app/python) runs them in-process on meshes in memory.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "cli/args.h"
#include "core/mesh.h"
#include "io/mesh_io.h"

namespace hwm::cli {

int cmd_info(int argc, char** argv);
int cmd_normalize(int argc, char** argv);
int cmd_embed(int argc, char** argv);
int cmd_extract(int argc, char** argv);
int cmd_verify(int argc, char** argv);
int cmd_attack(int argc, char** argv);
int cmd_metrics(int argc, char** argv);
int cmd_remesh(int argc, char** argv);
int cmd_stress_shapes(int argc, char** argv);  // the remesher's stress catalogue (watermark/remesh/stress_shapes.h)
int cmd_eval(int argc, char** argv);      // in app/batch (writes the ROC plot through engine/)
int cmd_fp_trial(int argc, char** argv);  // the robust detector's false positives, measured
int cmd_params(int argc, char** argv);    // the parameter table (docs/parameters.md)

// --triangulate and --max-vertices (a positive count; kDefaultMaxVertices when absent).
ReadOptions read_options(Args& args);
// Reads a mesh honouring read_options.
Mesh load_input(Args& args, const std::string& path);
// --precision and --binary.
WriteOptions write_options(Args& args);
// Writes OUT atomically; refuses to overwrite `input`.
void save_output(const Mesh& mesh, const std::string& out, const std::string& input, const WriteOptions& wo);
// Prints `text` to stdout, and with --json the JSON instead.
void print(const std::string& text);

}  // namespace hwm::cli
