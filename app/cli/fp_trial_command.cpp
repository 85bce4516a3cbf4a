// hwm fp-trial MESH --trials N: the robust detector's false positives, measured. Runs the blind robust
// extraction of MESH with N keys that did not mark it (passphrases "hwm fp-trial I", I = first .. first+N-1),
// every hypothesis on (synchronisation seeds, smoothing hypotheses) exactly as `hwm extract` would, and counts
// the readings that report an intact payload. The documented bound (docs/robust_sync.md) is the number of
// hypotheses each reading decoded times 2^-40; the trial checks that no wrong key gets past it in practice.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>

#include "cli/command_table.h"
#include "cli/commands.h"
#include "cli/params.h"
#include "core/error.h"
#include "core/stopwatch.h"
#include "schemes/robust.h"
#include "schemes/robust_coding.h"

namespace hwm::cli {

using nlohmann::json;

int cmd_fp_trial(int argc, char** argv) {
  Args args(argc, argv, 2, {"json", "triangulate", "soft-decoding", "hard-decoding", "paper"});
  if (args.positionals().size() != 1) throw usage_error("fp-trial");
  const std::string in = args.positionals()[0];
  const bool as_json = args.flag("json");
  const WatermarkParams p = parse_params(args);
  const int trials = args.integer("trials", 1000);
  const int first = args.integer("first", 0);
  if (trials < 1 || trials > 100000000) throw InvalidParameter("--trials must be between 1 and 100000000");
  if (first < 0) throw InvalidParameter("--first must be 0 or a positive key index");
  const ReadOptions ro = read_options(args);
  args.finish();
  const auto t0 = std::chrono::steady_clock::now();
  const Mesh mesh = read_mesh(in, ro);
  const Hierarchy h = analyze(mesh, analysis_options(p));
  if (h.num_levels() < 1) throw NotSemiregularError(in + ": not semiregular (" + h.stop_reason + ")");
  const RobustPlan plan = plan_robust(h, p.robust_bits, Keys::from_passphrase("hwm fp-trial"), p.robust);
  if (plan.ecc == RobustOptions::Ecc::kNone)
    throw InvalidParameter(in + ": the robust mark here carries no keyed check (ecc none: " + std::to_string(plan.used) +
                         " marked edges), so it never reports an intact payload and has nothing to trial");
  long long intact = 0, hypotheses_total = 0;
  int hypotheses_max = 0, undone_max = 0;
  double bound_max = 0, bound_sum = 0;
  std::vector<int> intact_keys;
  constexpr int kChunk = 512;
  for (int start = 0; start < trials; start += kChunk) {
    std::vector<Keys> keys;
    for (int i = start; i < std::min(trials, start + kChunk); ++i)
      keys.push_back(Keys::from_passphrase("hwm fp-trial " + std::to_string(first + i)));
    const std::vector<RobustExtraction> r = extract_robust_keys(h, p.robust_bits, keys, p.robust);
    for (size_t k = 0; k < r.size(); ++k) {
      hypotheses_total += r[k].hypotheses;
      hypotheses_max = std::max(hypotheses_max, r[k].hypotheses);
      undone_max = std::max(undone_max, r[k].smoothing_undone);
      const double b = robust_false_positive_bound(r[k].hypotheses);
      bound_max = std::max(bound_max, b);
      bound_sum += b;
      if (r[k].intact) {
        ++intact;
        intact_keys.push_back(first + start + static_cast<int>(k));
      }
    }
    if (!as_json && trials > kChunk)
      std::fprintf(stderr, "\rhwm fp-trial: %d of %d keys", std::min(trials, start + kChunk), trials);
  }
  if (!as_json && trials > kChunk) std::fprintf(stderr, "\n");
  json j = {{"input", in},
            {"levels", h.num_levels()},
            {"trials", trials},
            {"first_key", first},
            {"intact", intact},
            {"intact_keys", intact_keys},
            {"ecc", ecc_name(plan.ecc)},
            {"punctured", plan.punctured},
            {"coded_bits", plan.symbols},
            {"marked_edges", plan.used},
            {"check_bits", kRobustCheckBits},
            {"hypotheses_max", hypotheses_max},
            {"hypotheses_mean", static_cast<double>(hypotheses_total) / trials},
            {"false_positive_bound_max", bound_max},
            {"expected_false_positives", bound_sum},
            {"time_ms", ms_since(t0)}};
  if (as_json) print(j.dump(2) + "\n");
  else {
    std::ostringstream o;
    o << in << " (J = " << h.num_levels() << ", " << ecc_name(plan.ecc) << (plan.punctured ? " punctured" : "") << ", "
      << plan.symbols << " coded bits on " << plan.used << " edges): " << trials << " wrong keys, " << intact
      << " reported intact\n  hypotheses per reading up to " << hypotheses_max << ", bound per reading up to "
      << bound_max << " (" << kRobustCheckBits << "-bit check), expected false positives in the trial " << bound_sum << "\n";
    print(o.str());
  }
  if (intact > 0) {
    std::fprintf(stderr, "hwm fp-trial: %s: %lld wrong key(s) reported an intact payload\n", in.c_str(), intact);
    return 1;
  }
  return 0;
}

}  // namespace hwm::cli
