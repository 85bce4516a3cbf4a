// hwm: hierarchical watermarking of semiregular meshes. With a subcommand it runs headless; with
// --batch JOB.json it runs a batch job; otherwise it opens the viewer.
#include <malloc.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "cli/commands.h"
#include "core/error.h"

namespace {

const char* kUsage =
    "usage: hwm COMMAND ...\n"
    "  info FILE [--json] [--max-levels N]          mesh and multiresolution statistics\n"
    "  normalize IN OUT [--precision N]             centre and scale into the unit sphere\n"
    "  embed IN OUT --key K [...]                    embed robust / high-capacity / fragile marks\n"
    "  extract IN --key K [...]                      extract the robust and high-capacity marks\n"
    "  verify IN --key K [--map OUT.ply]             fragile authentication map\n"
    "  attack IN OUT --<attack> ... [--seed S]       apply an attack\n"
    "  metrics A B [--json] [--sampling metro|area]   Hausdorff, MRMS (Metro-style)\n"
    "Common options: --json, --triangulate, --precision N, --params FILE.json, --key-file FILE\n"
    "See docs/cli.md for every option.\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  // Keep freed large blocks in the heap (as the benchmarks do) so repeated work avoids page faults.
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  const std::string cmd = argv[1];
  try {
    using namespace hwm::cli;
    if (cmd == "info") return cmd_info(argc, argv);
    if (cmd == "normalize") return cmd_normalize(argc, argv);
    if (cmd == "embed") return cmd_embed(argc, argv);
    if (cmd == "extract") return cmd_extract(argc, argv);
    if (cmd == "verify") return cmd_verify(argc, argv);
    if (cmd == "attack") return cmd_attack(argc, argv);
    if (cmd == "metrics") return cmd_metrics(argc, argv);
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
