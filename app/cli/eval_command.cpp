// hwm eval MESH --key K [parameters] --out DIR: the evaluation harness (docs/evaluation.md).
#include <cstdio>
#include <filesystem>

#include "batch/eval_report.h"
#include "cli/command_table.h"
#include "cli/commands.h"
#include "cli/params.h"
#include "core/error.h"

namespace hwm::cli {

int cmd_eval(int argc, char** argv) {
  Args args(argc, argv, 2, {"no-roc", "no-benchmark", "quiet", "triangulate", "paper", "soft-decoding", "hard-decoding", "no-compare", "no-informed"});
  if (args.positionals().size() != 1)
    throw usage_error("eval");
  const std::string in = args.positionals()[0];
  WatermarkParams p = parse_params(args);
  EvalOptions o;
  o.params = p;
  o.key = args.get_or("key", o.key);
  if (auto r = args.get("robust")) o.robust = bits_from_hex(*r);
  o.hc_text = args.get_or("hc-text", o.hc_text);
  o.roc = !args.flag("no-roc");
  if (args.flag("no-informed")) o.connectivity.clear();
  o.roc_runs = args.integer("roc-runs", o.roc_runs);
  o.threads = args.integer("threads", 0);
  o.samples = static_cast<long long>(args.number("samples", 0));
  if (o.samples < 0) throw ParameterError("--samples must not be negative");
  const bool paper = args.flag("paper");
  o.grid = default_grid(!args.flag("no-benchmark") && !paper);
  if (paper) o.params.robust = paper_robust_mode(o.params.robust);
  // Unless it is the paper's, the robust mode runs side by side with the paper's scheme.
  if (!is_paper_mode(o.params.robust) && !args.flag("no-compare")) {
    o.compare = paper_robust_mode(o.params.robust);
  }
  const std::string out = args.get_or("out", "");
  const bool quiet = args.flag("quiet");
  const Mesh mesh = load_input(args, in);
  args.finish();
  if (out.empty()) throw ParameterError("hwm eval needs --out DIR");
  if (o.roc && o.roc_runs < 2) throw ParameterError("--roc-runs must be at least 2");
  if (!quiet)
    o.on_step = [](int done, int total, const std::string& what) {
      std::fprintf(stderr, "\r[eval] %d/%d %-40s", done, total, what.c_str());
      if (done == total) std::fprintf(stderr, "\n");
    };
  const EvalResult r = evaluate(mesh, o);
  app::write_eval_report(r, o, std::filesystem::path(in).filename().string(), out);
  print("evaluation of " + in + " written to " + out + " (results.md, results.csv, results.json" +
        (o.roc ? ", roc.csv, roc.png" : "") + ")\n");
  return 0;
}

}  // namespace hwm::cli
