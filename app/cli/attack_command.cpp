// hwm attack IN OUT --<attack> ...: every attack of Section VII and IV-D (watermark/attacks/attacks.h).
#include <nlohmann/json.hpp>

#include <sstream>

#include "cli/attack_params.h"
#include "cli/command_context.h"
#include "cli/command_table.h"
#include "cli/commands.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/mesh_asset.h"

namespace hwm::cli {

int cmd_attack(int argc, char** argv) {
  std::set<std::string> flags = attack_flags();
  flags.insert({"json", "triangulate", "binary"});
  Args args(argc, argv, 2, flags);
  if (args.positionals().size() != 2)
    throw usage_error("attack");
  const std::string in = args.positionals()[0], out = args.positionals()[1];
  const bool as_json = args.flag("json");
  const AttackOptions a = parse_attack(args);
  const auto region_out = args.get("region-out");
  WriteOptions wo;
  wo.binary = args.flag("binary");
  wo.precision = a.precision;
  // The file is kept: an attack that moves points only (noise, quantization, smoothing, similarity) writes
  // an output of the input's format with its UVs, normals and materials (mesh_asset.h).
  MeshAsset asset;
  const Mesh mesh = read_input_asset(in, read_options(args), asset);
  args.finish();
  if (!a.any()) throw InvalidParameter("no attack given (see hwm attack --help or docs/cli.md)");
  if (same_file(out, in)) throw Error(out + ": refusing to overwrite the input file; choose another output");
  AttackResult r;
  try {
    command_progress().phase("attacking");
    r = apply_attacks(mesh, a, command_progress());
  } catch (const ParameterError& e) {
    throw ParameterError(in + ": " + e.what());
  }
  std::vector<std::string> notes;
  if (!memory_output(out)) write_version(&asset, mesh, r.mesh, out, wo, &notes);
  keep_output(r.mesh);
  int in_region = 0;
  for (auto m : r.region) in_region += m;
  if (region_out) {
    std::ostringstream o;
    for (size_t i = 0; i < r.region.size(); ++i)
      if (r.region[i]) o << i << "\n";
    write_file_atomically(*region_out, o.str());
  }
  nlohmann::json j = {{"input", in},
                      {"output", out},
                      {"attack", attack_to_json(a)},
                      {"vertices", r.mesh.num_vertices()},
                      {"faces", r.mesh.num_faces()},
                      {"connectivity_changed", r.connectivity_changed},
                      {"region_vertices", in_region},
                      {"notes", notes}};
  if (as_json) {
    print(j.dump(2) + "\n");
    return 0;
  }
  std::ostringstream o;
  o << "attacked " << in << " (" << a.describe() << ") -> " << out << ": " << r.mesh.num_vertices() << " vertices, "
    << r.mesh.num_faces() << " faces";
  if (!r.region.empty()) o << ", " << in_region << " vertices in the region";
  if (r.connectivity_changed) o << "; connectivity changed, the semiregular structure is likely lost";
  o << "\n";
  for (const std::string& n : notes) o << "  note: " << n << "\n";
  print(o.str());
  return 0;
}

}  // namespace hwm::cli
