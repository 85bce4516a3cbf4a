// The hwm subcommands. Each returns the process exit status; errors are thrown as hwm::Error and
// reported by main() with a non-zero exit. They read, write and print through cli/command_context.h, so that
// the Python module (app/python) runs them in-process on meshes in memory.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "cli/args.h"
#include "core/mesh.h"
#include "io/mesh_io.h"
#include "informed/informed.h"
#include "remesh/remesher.h"
#include "schemes/hierarchical.h"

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
// The JSON of `hwm extract` (robust.bits / correlation / ber, high_capacity.text / hex / intact, fragile.*),
// shared by --batch.
nlohmann::json extraction_to_json(const Extraction& x, int robust_bits);
nlohmann::json fragile_json(const FragileVerification& v, bool with_ids);
// The JSON of `hwm extract SUSPECT --reference REF` (registration, robust), shared by --batch and the viewer.
nlohmann::json informed_to_json(const InformedExtraction& x, int robust_bits);

// The JSON of a remesh report (quality, level by level, the targets and what missed them, the sizes tried),
// shared by `hwm remesh` and --batch.
nlohmann::json remesh_to_json(const RemeshReport& r, const RemeshOptions& o);

// Prints `text` to stdout, and with --json the JSON instead.
void print(const std::string& text);

}  // namespace hwm::cli
