// hwm metrics A B: Metro-style distances (watermark/metrics/hausdorff.h) and, when A and B share
// connectivity, the per-vertex displacement.
#include <nlohmann/json.hpp>

#include <chrono>
#include <sstream>

#include "cli/command_context.h"
#include "cli/command_table.h"
#include "cli/commands.h"
#include "core/error.h"
#include "core/stopwatch.h"
#include "metrics/hausdorff.h"
#include "metrics/msdm.h"

namespace hwm::cli {

int cmd_metrics(int argc, char** argv) {
  Args args(argc, argv, 2, {"json", "triangulate", "no-msdm2"});
  if (args.positionals().size() != 2)
    throw usage_error("metrics");
  const std::string pa = args.positionals()[0], pb = args.positionals()[1];
  const bool as_json = args.flag("json");
  const bool want_msdm2 = !args.flag("no-msdm2");
  DistanceOptions o;
  const std::string sampling = args.get_or("sampling", "metro");
  if (sampling == "metro") o.sampling = SamplingMode::kMetro;
  else if (sampling == "area") o.sampling = SamplingMode::kArea;
  else throw InvalidParameter("--sampling takes metro or area, not '" + sampling + "'");
  const double samples = args.number("samples", 0);
  if (samples < 0 || samples > 1e10) throw InvalidParameter("--samples must be between 1 and 1e10");
  o.samples = static_cast<long long>(samples);
  o.threads = args.integer("threads", 0);
  if (o.threads < 0) throw InvalidParameter("--threads must not be negative");
  Msdm2Options mo;
  mo.msdm.stabiliser = args.number("msdm-stabiliser", mo.msdm.stabiliser);
  if (!(mo.msdm.stabiliser >= 0)) throw InvalidParameter("--msdm-stabiliser must be a non-negative number");
  const Mesh a = load_input(args, pa);
  const Mesh b = load_input(args, pb);
  args.finish();
  o.vertex_fields = false;
  const auto t0 = std::chrono::steady_clock::now();
  Progress& progress = command_progress();
  progress.phase("measuring");
  progress.set_range(0, want_msdm2 ? 0.5 : 0.9);
  const MeshDistance d = mesh_distance(a, b, o, progress);
  const double ms = ms_since(t0);
  nlohmann::json j = {{"a", pa},
                      {"b", pb},
                      {"sampling", sampling},
                      {"hd", d.hd},
                      {"mrms", d.mrms},
                      {"hd_relative", d.hd / d.bbox_diagonal},
                      {"mrms_relative", d.mrms / d.bbox_diagonal},
                      {"max_ab", d.ab.max},
                      {"max_ba", d.ba.max},
                      {"mean_ab", d.ab.mean},
                      {"mean_ba", d.ba.mean},
                      {"rms_ab", d.ab.rms},
                      {"rms_ba", d.ba.rms},
                      {"samples_ab", d.ab.samples},
                      {"samples_ba", d.ba.samples},
                      {"bbox_diagonal", d.bbox_diagonal},
                      {"same_connectivity", same_connectivity(a, b)},
                      {"time_ms", ms}};
  progress.phase("MSDM");
  if (same_connectivity(a, b)) j["msdm"] = msdm(a, b, mo.msdm, progress).msdm;
  progress.update(1);
  progress.set_range(0, 1);
  if (want_msdm2) {
    // A is the original, B the degraded mesh; MSDM2 needs no shared connectivity.
    const Msdm2Result m2 = msdm2(a, b, mo, progress);
    j["msdm2"] = m2.msdm2;
    j["msdm2_original_to_degraded"] = m2.original_to_degraded;
    j["msdm2_degraded_to_original"] = m2.degraded_to_original;
  }
  if (as_json) {
    print(j.dump(2) + "\n");
    return 0;
  }
  std::ostringstream s;
  s << pa << " vs " << pb << " (" << sampling << " sampling, " << d.ab.samples << " + " << d.ba.samples << " samples)\n"
    << "  A->B max " << d.ab.max << " mean " << d.ab.mean << " rms " << d.ab.rms << "\n"
    << "  B->A max " << d.ba.max << " mean " << d.ba.mean << " rms " << d.ba.rms << "\n"
    << "  HD " << d.hd << " (" << d.hd / d.bbox_diagonal << " of the diagonal), MRMS " << d.mrms << " ("
    << d.mrms / d.bbox_diagonal << "), bbox diagonal " << d.bbox_diagonal << "\n";
  if (j.contains("msdm")) s << "  MSDM " << j["msdm"].get<double>() << "\n";
  if (j.contains("msdm2"))
    s << "  MSDM2 " << j["msdm2"].get<double>() << " (original to degraded " << j["msdm2_original_to_degraded"].get<double>()
      << ", degraded to original " << j["msdm2_degraded_to_original"].get<double>() << ")\n";
  print(s.str());
  return 0;
}

}  // namespace hwm::cli
