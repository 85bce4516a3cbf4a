// hwm: hierarchical watermarking of semiregular meshes. With a subcommand it runs headless; with
// --batch JOB.json it runs a batch job; otherwise it opens the viewer.
#include <malloc.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "batch/batch.h"
#include "cli/args.h"
#include "cli/commands.h"
#include "core/error.h"
#include "viewer/viewer.h"

namespace {

const char* kUsage =
    "usage: hwm [FILE] [--script ACTIONS.json [--script-report OUT.json]]   open the viewer\n"
    "       hwm --batch JOB.json [--out DIR] [--quiet]   headless job through OSMesa (docs/batch.md)\n"
    "       hwm COMMAND ...\n"
    "  info FILE [--json] [--max-levels N]          mesh and multiresolution statistics\n"
    "  normalize IN OUT [--precision N]             centre and scale into the unit sphere\n"
    "  embed IN OUT --key K [...]                    embed robust / high-capacity / fragile marks\n"
    "  extract IN --key K [...]                      extract the robust and high-capacity marks\n"
    "  verify IN --key K [--map OUT.ply]             fragile authentication map\n"
    "  attack IN OUT --<attack> ... [--seed S]       apply an attack\n"
    "  metrics A B [--json] [--sampling metro|area]   Hausdorff, MRMS (Metro-style)\n"
    "  eval MESH --key K --out DIR [--roc-runs N]     attack grid, Tables III-VI, ROC\n"
    "  remesh IN OUT --base-vertices N --levels J     semiregular remeshing of any manifold mesh\n"
    "Common options: --json, --triangulate, --precision N, --params FILE.json, --key-file FILE\n"
    "See docs/cli.md for every option.\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  // Keep freed large blocks in the heap (as the benchmarks do) so repeated work avoids page faults.
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  const std::string cmd = argc >= 2 ? argv[1] : "";
  try {
    using namespace hwm::cli;
    if (cmd == "--batch") {
      Args args(argc, argv, 2, {"quiet"});
      if (args.positionals().size() != 1) throw hwm::ParameterError("usage: hwm --batch JOB.json [--out DIR] [--quiet]");
      const std::string out = args.get_or("out", "");
      const bool quiet = args.flag("quiet");
      args.finish();
      return hwm::app::run_batch(args.positionals()[0], out, quiet);
    }
    if (cmd.empty() || cmd.rfind("--", 0) == 0 || cmd.find('.') != std::string::npos || cmd.find('/') != std::string::npos) {
      Args args(argc, argv, 1, {});
      hwm::app::ViewerOptions vo;
      if (args.positionals().size() > 1) throw hwm::ParameterError("the viewer opens one mesh at a time");
      if (!args.positionals().empty()) vo.file = args.positionals()[0];
      vo.script = args.get_or("script", "");
      vo.script_report = args.get_or("script-report", "");
      vo.width = args.integer("width", vo.width);
      vo.height = args.integer("height", vo.height);
      args.finish();
      return hwm::app::run_viewer(vo);
    }
    if (cmd == "info") return cmd_info(argc, argv);
    if (cmd == "normalize") return cmd_normalize(argc, argv);
    if (cmd == "embed") return cmd_embed(argc, argv);
    if (cmd == "extract") return cmd_extract(argc, argv);
    if (cmd == "verify") return cmd_verify(argc, argv);
    if (cmd == "attack") return cmd_attack(argc, argv);
    if (cmd == "metrics") return cmd_metrics(argc, argv);
    if (cmd == "eval") return cmd_eval(argc, argv);
    if (cmd == "remesh") return cmd_remesh(argc, argv);
    std::fprintf(stderr, "hwm: unknown command '%s'\n%s", cmd.c_str(), kUsage);
    return 2;
  } catch (const hwm::Error& e) {
    std::fprintf(stderr, "hwm %s: error: %s\n", cmd.c_str(), e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hwm %s: error: %s\n", cmd.c_str(), e.what());
    return 1;
  }
}
