// The command table (cli/command_table.h) and the texts printed from it.
#include "cli/command_table.h"

#include <algorithm>
#include <cstring>
#include <sstream>

#include "cli/args.h"
#include "cli/commands.h"

namespace hwm::cli {

namespace {

std::vector<CommandForm> make_table() {
  return {
      {"info", "hwm info FILE [--json] [--max-levels N]",
       "          [--hc-step S] [--triangulate] [--primitive N] [--max-vertices N] [--no-weld] [--weld-tolerance D]",
       "counts, topology, problems and what would fix them, levels J, per-level statistics, high-capacity trade-off",
       "describes any file it can parse (exit 0): format, counts, faces by sides, components, boundary loops, every "
       "problem (isolated, degenerate, duplicate, non-manifold, inconsistently oriented) with examples, whether it "
       "is usable and what would make it so (`usable`, `usable_with_triangulate`, `problems`, `suggestions`); for "
       "a valid mesh, levels J, per-level statistics and the high-capacity mark's capacity against robustness at "
       "each level H (`high_capacity`; `--hc-step S`: at another largest step); exit 1 only for a file it cannot "
       "parse",
       "docs/formats.md, docs/wavelet.md, docs/high_capacity.md"},
      {"normalize", "hwm normalize IN OUT [--precision N]", "          [--binary] [--triangulate]",
       "bounding-box centre to the origin, into the unit sphere",
       "bounding-box centre to the origin, farthest vertex at distance 1", "Section VII-A"},
      {"embed",
       "hwm embed IN OUT --key K [--robust HEX | --robust-text S] [--hc-text S | --hc-file F] [--fragile]\n"
       "          [--precision N] [--params FILE.json] [--save-params FILE.json] [--json]",
       "          [--key-file F] [--sync length|topology] [--ecc none|check|conv] [--soft-decoding | --hard-decoding]\n"
       "          [--paper] [--robust-primitive norm|smoothed] [--robust-rings N]\n"
       "          [--epsilon-rob E] [--alpha-rob A] [--robust-max-edges N] [--seed-candidates N] [--hc-level H]\n"
       "          [--hc-scheme coded|paper] [--hc-step S] [--hc-robustness B] [--G G] [--epsilon-hc E] [--alpha-hc A]\n"
       "          [--M M] [--delta-theta D] [--delta-r D] [--alpha-theta A] [--alpha-r A] [--fragile-tolerance D]\n"
       "          [--storage default|exact|float32|digits:N|decimals:N]\n"
       "          [--max-levels J] [--binary] [--draco-bits N] [--recompute-normals] [--primitive N]",
       "embed the robust, high-capacity and fragile marks",
       "embeds the robust (`--robust HEX` / `--robust-text S`), high-capacity (`--hc-text S` / `--hc-file F`) and "
       "fragile (`--fragile`) marks; `--save-params FILE`",
       "docs/parameters.md, docs/keys.md"},
      {"extract", "hwm extract IN --key K [--expect-robust HEX] [--params FILE.json] [--json]",
       "          [--robust-bits R] [robust options] [--unsmooth N] [--unsmooth-lambda L] [--primitive N]\n"
       "          [--no-weld] [--weld-tolerance D]",
       "extract the marks, J found by itself",
       "the three marks, J found by itself (`levels`, `levels_tried`, `found`); the robust payload read in its "
       "frame (`robust.bits`, `robust.kind`, `robust.text` for `--robust-text`, `robust.frame_bits`; `--robust-bits "
       "N` or `--paper` read N bits unframed); with `--expect-robust HEX` the correlation and BER; JSON fields "
       "`robust.correlation`, `robust.ber`, `robust.intact`, `robust.false_positive_bound`, `high_capacity.text` / "
       "`hex` / `intact`, `fragile.*`",
       "docs/parameters.md, docs/robust_sync.md"},
      {"extract", "hwm extract SUSPECT --key K --reference REF [--expect-robust HEX] [--json]",
       "          SUSPECT of any connectivity, REF the owner's semiregular mesh (watermarked or original)",
       "informed extraction: the robust mark after decimation, remeshing, cropping",
       "informed extraction of the robust mark from any triangle mesh (decimated, remeshed, subdivided, cropped, "
       "non-manifold, in any pose and scale): registration to the semiregular REF (the watermarked or the original "
       "mesh), resampling, detection with erasures; JSON `registration.{scale, rotation, translation, "
       "rms_residual, overlap, matched, resampled, erased, symmetries, turns_screened, turn_deg}` and "
       "`robust.{erased_edges, bits_read, hypotheses}`; "
       "exit 1 and \"the suspect does not match the reference: ...\" when the suspect is not REF's shape",
       "docs/informed.md"},
      {"verify", "hwm verify IN --key K [--map OUT.ply] [--params FILE.json] [--storage S | --fragile-tolerance D] [--json]",
       "          [--paper]", "the fragile authentication map",
       "the fragile authentication map (valid white, invalid red, structure lost blue); says what storage tolerance "
       "the mark was made for and where the steps came from (`fragile.steps_source`, `scale`); a mesh that is not "
       "semiregular everywhere is authenticated where its 1-to-4 groups are intact (`fragile.partial`, "
       "`fragile.structure_lost_vertices`)",
       "Section VI-B, docs/fragile.md"},
      {"attack",
       "hwm attack IN OUT [--reorder] [--similarity] [--noise A] [--smooth N [--lambda L]] [--quantize B\n"
       "          [--quantize-mode center|bbox]] [--precision N] [--local-noise A | --local-pull D | --local-rotate DEG\n"
       "          --center VERTEX --radius R] [--crop F] [--simplify RATIO] [--cluster F] [--quadric R]\n"
       "          [--subdivide midpoint|loop] [--seed S] [--json]",
       "          [--rotate-axis X,Y,Z --rotate-deg D --translate X,Y,Z --scale S] [--noise-kind uniform|gaussian|binary]\n"
       "          [--vertices I,J,...] [--region-out FILE]",
       "apply attacks (Sections IV-D and VII), other tools' operators included", "every attack of Section VII and IV-D",
       "docs/attacks.md"},
      {"metrics", "hwm metrics A B [--sampling metro|area] [--samples N] [--threads N] [--json]",
       "          [--no-msdm2] [--msdm-stabiliser K]", "Hausdorff, MRMS (Metro-style), MSDM, MSDM2",
       "Metro-style HD, MRMS, one-sided max / mean / RMS, MSDM when the connectivity matches, MSDM2 (A the original; "
       "`--no-msdm2` skips it; `--msdm-stabiliser K` sets the K of both, 1 by default, 0 for the 2006 paper's bare "
       "ratios)",
       "docs/metrics.md"},
      {"eval", "hwm eval MESH --key K --out DIR [--roc-runs N] [--no-roc] [--no-benchmark] [--paper] [parameters]",
       "          [--robust HEX] [--hc-text S] [--no-compare] [--no-informed] [--samples N] [--threads N] [--quiet]",
       "the attack grid, the paper's Tables III-VI, ROC", "attack grid, Tables III-VI, ROC", "docs/evaluation.md"},
      {"remesh", "hwm remesh IN OUT --base-vertices N|auto --levels J [--normalize] [--json]",
       "          [--passes N] [--relax-rounds N] [--coverage-rounds N] [--iterations N] [--repair-rounds N]\n"
       "          [--angle-rounds N] [--coverage W] [--relaxation W] [--max-hd PERCENT] [--max-rms PERCENT]\n"
       "          [--min-angle DEG] [--max-flipped N] [--budget S] [--strict | --allow-missed] [--no-propose]\n"
       "          [--precision N]\n"
       "          a missed target writes the best state reached after a warning and proposes the base size that\n"
       "          meets them all (verified by remeshing at it, within --budget S, 60 s by default); --strict writes\n"
       "          nothing and exits 3",
       "semiregular remeshing of any manifold mesh",
       "semiregular remeshing of a manifold mesh, checked against HD, RMS, flipped triangles and an angle floor at "
       "every level; a missed target writes the best state reached after a warning and proposes a base size "
       "(`--strict` writes nothing and exits 3); `auto` searches the smallest size that meets them (`--budget S`, "
       "60 s by default); JSON `level_quality`, `targets`, `targets_met`, `missed`, `written`, `tried`, "
       "`proposed_base_vertices`",
       "docs/remesh.md"},
      {"stress-shapes", "hwm stress-shapes OUT_DIR [--only NAME,...]", "          [--precision N] [--binary] [--json]",
       "the remesher's stress catalogue as OFF files",
       "writes the remesher's stress catalogue (thin legs, fingers, a standing figure, spikes, creases, genus 5, an "
       "open tube, slivers, 100x density) as OFF files",
       "docs/remesh.md"},
      {"stress-shapes", "hwm stress-shapes --list [--json]", "", "the shapes of the catalogue and what each stresses",
       "names the catalogue's shapes, what each stresses and which are held out of tuning", "docs/remesh.md"},
      {"params", "hwm params [--markdown | --json]", "", "every parameter: option, key, range, default, meaning",
       "the parameter table: every parameter's option, params-file key, paper symbol, range, default, unit and "
       "meaning (docs/parameters.md is its `--markdown` output)",
       "docs/parameters.md"},
      {"fp-trial", "hwm fp-trial MESH --trials N [--first K] [--json]",
       "          [--robust-bits R] [--params FILE.json] [robust options]", "the robust detector's false positives",
       "the robust detector's false positives, measured: the blind extraction with N keys that did not mark MESH "
       "(passphrases `hwm fp-trial K` ...), every hypothesis on; JSON `intact`, `intact_keys`, `hypotheses_max`, "
       "`false_positive_bound_max`, `expected_false_positives`, `ecc`, `punctured`; exit 1 when any wrong key reads "
       "an intact payload",
       "docs/robust_sync.md"},
      {"help", "hwm help [COMMAND | batch | viewer] [--markdown | --readme]", "", "this list, a command's options, or the documents' command lists",
       "`hwm --help` or a command's `--help`; `--markdown` prints this table, `--readme` the README's command list",
       "docs/cli.md"},
      {"", "hwm [FILE] [--size WxH] [--ui-scale S] [--script ACTIONS.json [--script-report OUT.json]]", "",
       "the viewer", "the viewer: load, tune, embed, attack, extract and verify with the mouse and keys; `--script` "
       "runs a list of actions and writes a report", "docs/viewer.md"},
      {"--batch", "hwm --batch JOB.json [--out DIR] [--quiet]", "", "headless job, renders through OSMesa",
       "headless job with OSMesa renders", "docs/batch.md"},
  };
}

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

std::string escape_pipes(const std::string& s) {
  std::string r;
  for (char c : s) r += c == '|' ? std::string("\\|") : std::string(1, c);
  return r;
}

}  // namespace

const std::vector<CommandForm>& command_table() {
  static const std::vector<CommandForm> table = make_table();
  return table;
}

bool is_command(const std::string& name) {
  const auto& t = command_table();
  return !name.empty() && name != "--batch" &&
         std::any_of(t.begin(), t.end(), [&](const CommandForm& f) { return f.name == name; });
}

std::string usage_text() {
  std::ostringstream o;
  o << "usage: hwm COMMAND ...   (hwm COMMAND --help: every option; docs/cli.md)\n";
  for (const CommandForm& f : command_table()) {
    std::string line = "  " + first_line(f.usage) + (f.usage.find('\n') != std::string::npos ? " ..." : "");
    o << line << "\n      " << f.summary << "\n";
  }
  o << "Common options: --json, --triangulate, --precision N, --params FILE.json, --key-file FILE,\n"
       "  --primitive N (glTF), --no-weld, --weld-tolerance D\n"
       "Formats: OBJ, OFF, PLY, STL (read), .gz of the first three (read), glTF 2.0 .gltf/.glb with Draco\n";
  return o.str();
}

std::string command_help(const std::string& name) {
  std::string s, docs;
  for (const CommandForm& f : command_table()) {
    if (f.name != name) continue;
    s += f.usage + "\n" + (f.options.empty() ? "" : f.options + "\n");
    if (docs.find(f.docs) == std::string::npos) docs += (docs.empty() ? "" : ", ") + f.docs;
  }
  return s.empty() ? s : s + "See " + docs + ".\n";
}

InvalidParameter usage_error(const std::string& name) {
  std::string s;
  for (const CommandForm& f : command_table())
    if (f.name == name) {
      std::string u = f.usage;
      for (size_t p = 0; (p = u.find('\n', p)) != std::string::npos; p += 2) u.replace(p, 1, "\n ");
      s += (s.empty() ? "usage: " : "\n       ") + u;
    }
  return InvalidParameter(s);
}

std::string commands_markdown() {
  std::ostringstream o;
  o << "| command | what it does | documentation |\n|---|---|---|\n";
  for (const CommandForm& f : command_table()) {
    const bool more = f.usage.find('\n') != std::string::npos;
    o << "| `" << escape_pipes(first_line(f.usage)) << (more ? " ..." : "") << "` | " << f.description << " | "
      << f.docs << " |\n";
  }
  return o.str();
}

std::string commands_readme() {
  std::ostringstream o;
  for (const CommandForm& f : command_table()) o << f.usage << "\n    " << f.summary << "\n";
  return o.str();
}

int cmd_help(int argc, char** argv) {
  Args args(argc, argv, 2, {"markdown", "readme", "batch"});
  const bool markdown = args.flag("markdown"), readme = args.flag("readme"), batch = args.flag("batch");
  args.finish();
  if (args.positionals().size() > 1 || markdown + readme + batch > 1 ||
      ((markdown || readme || batch) && !args.positionals().empty()))
    throw usage_error("help");
  // The batch runner and the viewer by name too: hwm help --batch, hwm help batch, hwm help viewer.
  const std::string name = batch ? "--batch" : args.positionals().empty() ? "" : args.positionals()[0];
  if (markdown) print(commands_markdown());
  else if (readme) print(commands_readme());
  else if (name.empty() && !batch) print(usage_text());
  else if (name == "--batch" || name == "batch") print(command_help("--batch"));
  else if (name == "viewer") print(command_help(""));
  else if (is_command(name)) print(command_help(name));
  else throw InvalidParameter("unknown command '" + name + "'; `hwm help` lists them");
  return 0;
}

}  // namespace hwm::cli
