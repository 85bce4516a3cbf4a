// hwm: hierarchical watermarking of semiregular meshes. With a subcommand it runs headless; with
// --batch JOB.json it runs a batch job; otherwise it opens the viewer.
#include <malloc.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <map>
#include <csignal>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <tuple>

#include "batch/batch.h"
#include "cli/args.h"
#include "cli/command_table.h"
#include "cli/commands.h"
#include "core/error.h"
#include "viewer/prefs.h"
#include "viewer/viewer.h"

namespace {

// The heap grows in steps of up to 2 GiB of address space (half the machine's memory at most, a quarter of an
// address-space limit; no memory until touched), advised for transparent huge pages: a command touches tens
// of MB to a few GB once, and on a virtual machine each 4 KiB page fault cost more than the work on it (hwm
// normalize of a 6.5 MB OFF: 120 ms, 60 of them page faults; at 4M vertices a 256 MiB step left 1 GB on
// 4 KiB pages and made verify twice as slow per vertex). All threads allocate from this one heap (TBB's
// workers too). Where the kernel gives no huge pages (THP off) this changes nothing; the sanitizers'
// allocators ignore it.
void huge_page_heap() {
  size_t pad = std::clamp<size_t>(static_cast<size_t>(sysconf(_SC_PHYS_PAGES)) * static_cast<size_t>(sysconf(_SC_PAGESIZE)) / 2,
                                  size_t{256} << 20, (size_t{2} << 30) - (size_t{2} << 20));
  struct rlimit as {};
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY)
    pad = std::max<size_t>(size_t{16} << 20, std::min<size_t>(pad, as.rlim_cur / 4));
  mallopt(M_ARENA_MAX, 1);
  mallopt(M_TOP_PAD, static_cast<int>(pad));
  void* probe = std::malloc(1u << 20);  // beyond what the heap holds: it grows by the pad now
  char* top = static_cast<char*>(sbrk(0));
  const uintptr_t page = 2u << 20;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(probe) + page - 1) & ~(page - 1);
  if (reinterpret_cast<uintptr_t>(top) > begin)
    madvise(reinterpret_cast<void*>(begin), reinterpret_cast<uintptr_t>(top) - begin, MADV_HUGEPAGE);
  std::free(probe);
}

// The viewer's options: hwm [FILE] [--size WxH] [--ui-scale S] [--script F [--script-report R]].
int viewer_main(int argc, char** argv) {
  hwm::cli::Args args(argc, argv, 1, {});
  hwm::app::ViewerOptions vo;
  if (args.positionals().size() > 1) throw hwm::ParameterError("the viewer opens one mesh at a time");
  if (!args.positionals().empty()) vo.file = args.positionals()[0];
  vo.script = args.get_or("script", "");
  vo.script_report = args.get_or("script-report", "");
  if (args.has("size")) std::tie(vo.width, vo.height) = hwm::app::parse_window_size(args.get_or("size", ""), "--size");
  vo.width = args.integer("width", vo.width);
  vo.height = args.integer("height", vo.height);
  if (args.has("ui-scale")) {
    const std::string text = args.get_or("ui-scale", "");
    vo.ui_scale = static_cast<float>(args.number("ui-scale", 1));
    if (!(vo.ui_scale >= 0.75f && vo.ui_scale <= 2.5f))
      throw hwm::InvalidParameter("--ui-scale must be a number from 0.75 to 2.5, not " + text);
  }
  args.finish();
  return hwm::app::run_viewer(vo);
}

int batch_main(int argc, char** argv) {
  hwm::cli::Args args(argc, argv, 2, {"quiet"});
  if (args.positionals().size() != 1) throw hwm::cli::usage_error("--batch");
  const std::string out = args.get_or("out", "");
  const bool quiet = args.flag("quiet");
  args.finish();
  return hwm::app::run_batch(args.positionals()[0], out, quiet);
}

// The subcommands by name (cli/command_table.h has their synopses).
using Command = int (*)(int, char**);
const std::map<std::string, Command>& commands() {
  using namespace hwm::cli;
  static const std::map<std::string, Command> table = {
      {"info", cmd_info},       {"normalize", cmd_normalize}, {"embed", cmd_embed},
      {"extract", cmd_extract}, {"verify", cmd_verify},       {"attack", cmd_attack},
      {"metrics", cmd_metrics}, {"eval", cmd_eval},           {"remesh", cmd_remesh},
      {"stress-shapes", cmd_stress_shapes}, {"fp-trial", cmd_fp_trial}, {"params", cmd_params},
      {"help", cmd_help}};
  return table;
}

// The error's message and, for the kinds a user can act on, a hint; the exit status by meaning: 2 for a usage
// error (InvalidParameter), 1 for every failure of the work.
int report_error(const std::string& who, const std::string& cmd) {
  try {
    throw;
  } catch (const hwm::InvalidParameter& e) {
    std::fprintf(stderr, "%s: error: %s\n", who.c_str(), e.what());
    std::fprintf(stderr, "%s: hint: `%s --help` lists the options, `hwm params` every parameter's range "
                         "(docs/parameters.md)\n", who.c_str(), who.c_str());
    return 2;
  } catch (const hwm::NotSemiregularError& e) {
    std::fprintf(stderr, "%s: error: %s\n", who.c_str(), e.what());
    std::fprintf(stderr, "%s: hint: `hwm remesh IN OUT --base-vertices 200 --levels 4` makes a semiregular mesh "
                         "of any manifold triangle mesh (docs/remesh.md)\n", who.c_str());
    return 1;
  } catch (const hwm::MeshError& e) {
    std::fprintf(stderr, "%s: error: %s\n", who.c_str(), e.what());
    if (cmd != "info")
      std::fprintf(stderr, "%s: hint: `hwm info FILE` describes everything the file holds and what would "
                           "make it usable\n", who.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", who.c_str(), e.what());
    return 1;
  }
}

// `hwm COMMAND ... --help` (or -h anywhere after the command).
bool asks_for_help(int argc, char** argv) {
  for (int i = 2; i < argc; ++i)
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) return true;
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))) {
    std::fputs(hwm::cli::usage_text().c_str(), stdout);
    return 0;
  }
  if (argc >= 2 && !std::strcmp(argv[1], "--version")) {
    std::printf("hwm %s\n", HWM_VERSION);
    return 0;
  }
  // Keep freed large blocks in the heap (as the benchmarks do) so repeated work avoids page faults.
  // A write beyond `ulimit -f` fails with EFBIG (the atomic writer then removes its temporary file and
  // reports it) instead of killing the process with SIGXFSZ half-way through.
  std::signal(SIGXFSZ, SIG_IGN);
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  huge_page_heap();
  const std::string cmd = argc >= 2 ? argv[1] : "";
  // The viewer's first argument is a file or an option; its messages say plain "hwm", the others "hwm embed".
  const bool viewer = cmd.empty() || cmd.rfind("--", 0) == 0 || cmd.find('.') != std::string::npos ||
                      cmd.find('/') != std::string::npos;
  const std::string who = viewer && cmd != "--batch" ? std::string("hwm") : "hwm " + cmd;
  if (argc >= 3 && (hwm::cli::is_command(cmd) || cmd == "--batch") && asks_for_help(argc, argv)) {
    std::fputs(hwm::cli::command_help(cmd).c_str(), stdout);
    return 0;
  }
  try {
    if (cmd == "--batch") return batch_main(argc, argv);
    if (viewer) return viewer_main(argc, argv);
    const auto it = commands().find(cmd);
    if (it != commands().end()) return it->second(argc, argv);
    std::fprintf(stderr, "hwm: unknown command '%s'\n%s", cmd.c_str(), hwm::cli::usage_text().c_str());
    return 2;
  } catch (...) {
    return report_error(who, cmd);
  }
}
