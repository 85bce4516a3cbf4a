// hwm extract / verify (Sections IV to VI): thin wrappers over watermark/schemes (hwm embed: embed_command.cpp).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <optional>
#include <span>
#include <sstream>

#include "cli/command_context.h"
#include "cli/command_table.h"
#include "cli/commands.h"
#include "cli/params.h"
#include "core/error.h"
#include "core/stopwatch.h"
#include "io/atomic_file.h"
#include "io/mesh_asset.h"
#include "informed/informed.h"
#include "schemes/hierarchical.h"
#include "schemes/robust_coding.h"
#include "report/reports.h"

namespace hwm::cli {

namespace {

using json = nlohmann::json;

// Reads `in` as read_mesh does, keeping validation's half-edge table in `opposites` for the analysis (the
// input's connectivity is built once per command).
Mesh read_keeping_opposites(const std::string& in, const ReadOptions& ro, std::vector<int>& opposites) {
  ReadOptions with_opposites = ro;
  with_opposites.opposites = &opposites;
  return read_input(in, with_opposites);
}

}  // namespace

// hwm extract SUSPECT --reference REF: the informed route (docs/informed.md).
int extract_with_reference(const std::string& in, const std::string& ref, const WatermarkParams& p, const Keys& keys,
                           const std::optional<Bits>& expected, const ReadOptions& ro, bool as_json) {
  const auto t0 = std::chrono::steady_clock::now();
  ReadOptions soup = ro;
  soup.validate = false;  // the suspect may be non-manifold (vertex clustering), so only a soup is asked of it
  Mesh suspect = read_input(in, soup);
  validate_soup(suspect, in);
  const Mesh reference = read_input(ref, ro);
  Progress& progress = command_progress();
  progress.phase("analysing the reference");
  progress.set_range(0, 0.1);
  const Hierarchy h = analyze_semiregular(reference, ref, 1, analysis_options(p), progress);
  progress.phase("registering and reading");
  progress.set_range(0.1, 1);
  const InformedExtraction x = extract_informed(suspect, reference, h, keys, p, p.robust_bits, expected, {}, progress);
  progress.set_range(0, 1);
  json j = report::informed_json(x, p.robust_bits);
  j["input"] = in;
  j["reference"] = ref;
  j["time_ms"] = ms_since(t0);
  if (as_json) print(j.dump(2) + "\n");
  if (!x.matched) {
    if (!as_json) warn("extract", in + ": " + x.mismatch);
    return 1;
  }
  if (as_json) return 0;
  const Registration& r = x.registration;
  std::ostringstream o;
  o << in << " against " << ref << " (J = " << x.levels << ")\n";
  o << "  registration: scale " << r.transform.scale << ", RMS residual " << r.rms_residual * 100
    << "% of the diagonal, " << r.overlap * 100 << "% of the suspect's vertices on the reference surface\n";
  if (const std::string sym = report::symmetry_text(x); !sym.empty()) o << "  symmetry: " << sym << "\n";
  o << "  resampled " << x.resampling.by_ray + x.resampling.by_closest << " of " << reference.num_vertices()
    << " reference vertices, " << x.resampling.erased_count << " erased\n";
  if (!x.robust) o << "  robust: " << x.robust_error << "\n";
  else {
    const RobustExtraction& rb = *x.robust;
    if (!expected && rb.checked && !rb.intact) {
      o << "  robust: no robust mark found with this key (" << rb.hypotheses << " hypotheses, none verifies)\n";
    } else {
      o << "  robust: " << bits_to_hex(rb.bits);
      if (expected && rb.correlation) o << "  correlation " << *rb.correlation << ", BER " << *rb.ber;
      if (rb.checked) o << (rb.intact ? "  intact" : "  not intact");
      if (rb.intact && rb.text)
        if (const auto text = report::robust_text(rb.bits)) o << ", as text: " << *text;
      if (rb.smoothing_undone > 0) o << " (after undoing " << rb.smoothing_undone << " smoothing iterations)";
      o << " (" << x.reading << " reading, J = " << x.levels << ")\n";
    }
    o << "  " << rb.erased_edges << " of " << rb.edges_used << " marked edges erased, " << rb.bits_read << " of "
      << (rb.frame_bits > 0 ? rb.frame_bits : p.robust_bits) << (rb.frame_bits > 0 ? " frame" : " payload")
      << " bits read\n";
  }
  print(o.str());
  return 0;
}

namespace {

// What `hwm extract` was asked.
struct ExtractOptions {
  std::string in;
  bool as_json = false;
  WatermarkParams params;  // robust_bits 0: the payload read in its frame
  Keys keys;
  std::optional<Bits> expected;
  ReadOptions read;
  std::optional<std::string> reference;
};

// The robust payload is read in its frame (its length and kind from its header), except under --paper or with
// --robust-bits, which read that many bits as the paper's scheme embeds them (or an older output).
ExtractOptions parse_extract(int argc, char** argv) {
  Args args(argc, argv, 2, {"json", "triangulate", "soft-decoding", "hard-decoding", "paper"});
  if (args.positionals().size() != 1) throw usage_error("extract");
  ExtractOptions e;
  e.in = args.positionals()[0];
  e.as_json = args.flag("json");
  e.params = parse_params(args);
  e.keys = parse_key(args);
  const bool unframed = args.has("robust-bits") || is_paper_mode(e.params.robust);
  if (const auto x = args.get("expect-robust")) {
    try {
      e.expected = bits_from_hex(*x);
    } catch (const ParameterError& ex) {
      throw InvalidParameter(std::string("--expect-robust: ") + ex.what());
    }
    if (!args.has("robust-bits")) e.params.robust_bits = static_cast<int>(e.expected->size());
  }
  if (!unframed) e.params.robust_bits = 0;
  e.read = read_options(args);
  e.reference = args.get("reference");
  args.finish();
  return e;
}

// The input's hierarchy. A file that holds the marked model beside other parts (a scene merged by another
// tool): its largest semiregular component is read (`component` its vertices, `components` their count).
Hierarchy analyse_for_extraction(const Mesh& mesh, const ExtractOptions& e, std::vector<int> opposites,
                                 std::vector<int>& component, int& components) {
  Progress& progress = command_progress();
  progress.phase("analysing");
  progress.set_range(0, 0.2);
  Hierarchy h = analyze(mesh, analysis_options(e.params), progress, std::move(opposites));
  components = 1;
  if (h.num_levels() < 1) {
    Hierarchy part = analyze_largest_component(mesh, analysis_options(e.params), component, components);
    if (part.num_levels() >= 1) h = std::move(part);
  }
  if (h.num_levels() < 1)
    throw NotSemiregularError(e.in + ": the mesh lost its semiregular structure (or never had it), nothing can be extracted (" +
                              h.stop_reason + (components > 1 ? "; none of its " + std::to_string(components) +
                                                                    " components is semiregular either" : std::string()) + ")");
  return h;
}

// The high-capacity line. A length field that exceeds the capacity is what any unmarked level or wrong key
// reads: no mark. A plausible length whose checksum fails is a mark that was damaged (or a one in 2^32
// coincidence).
std::string high_capacity_text(const json& hc, bool none_found, const std::string& where) {
  if (hc.contains("error")) return "  high-capacity: " + hc["error"].get<std::string>() + "\n";
  if (hc["intact"].get<bool>())
    return "  high-capacity: intact, " + std::to_string(hc["bytes"].get<size_t>()) + " bytes" +
           (hc.contains("text") ? ": " + hc["text"].get<std::string>() : "") + "\n";
  if (!none_found && hc["problem"].get<std::string>() == "checksum mismatch")
    return "  high-capacity: a high-capacity frame " + where + " whose keyed checksum does not match: damaged, not intact\n";
  return "  high-capacity: no high-capacity mark with this key " + where + "\n";
}

// The text report of a blind extraction. Where no J reads a mark, the deepest reading's fields are noise: it
// says so instead of quoting them; a payload with a check that does not verify is no reading either.
std::string extraction_text(const ExtractOptions& e, const Extraction& x, const json& j, int analysed_levels,
                            const std::vector<int>& component, int components, int vertices) {
  const bool robust_read = x.robust && x.robust->checked && x.robust->intact;
  const bool hc_read = x.high_capacity && x.high_capacity->payload.intact;
  const bool searched = e.params.max_levels < 0 && x.levels_tried > 1;
  const bool none_found = searched && !robust_read && !hc_read;
  const std::string where = none_found ? "at any J from " + std::to_string(analysed_levels) + " to 1"
                                       : "at J = " + std::to_string(x.levels);
  std::ostringstream o;
  o << e.in << " (J = " << x.levels;
  if (searched && !none_found) o << ", found after reading " << x.levels_tried << " of the " << analysed_levels << " levels";
  if (none_found) o << "; " << x.levels_tried << " levels read, no mark found with this key";
  o << ")\n";
  if (!component.empty())
    o << "  read on the largest semiregular component: " << component.size() << " of " << vertices
      << " vertices (the file holds " << components << " components)\n";
  const json& rj = j["robust"];
  if (none_found) {
    o << "  robust: no robust mark found with this key " << where;
    if (x.robust && x.robust->checked) o << " (" << x.robust->hypotheses << " hypotheses, none verifies)";
    o << "\n";
  } else if (rj.contains("error")) {
    o << "  robust: " << rj["error"].get<std::string>() << "\n";
  } else if (!e.expected && x.robust->checked && !x.robust->intact) {
    o << "  robust: no robust mark found with this key " << where << " (" << x.robust->hypotheses
      << " hypotheses, none verifies)\n";
  } else {
    o << "  robust: " << rj["bits"].get<std::string>();
    if (e.expected) o << "  correlation " << rj["correlation"].get<double>() << ", BER " << rj["ber"].get<double>();
    const json& intact = rj["intact"];
    if (!intact.is_null()) o << (intact.get<bool>() ? "  intact" : "  not intact");
    if (rj.contains("text")) o << ", as text: " << rj["text"].get<std::string>();
    if (x.robust->smoothing_undone > 0) o << " (after undoing " << x.robust->smoothing_undone << " smoothing iterations)";
    o << "\n";
  }
  o << high_capacity_text(j["high_capacity"], none_found, where);
  const FragileVerification& v = x.fragile;
  o << "  fragile: " << v.valid_vertices << " valid, " << v.invalid_vertices << " invalid vertices"
    << (v.found ? "" : " (no fragile mark with this key reads here)") << "\n";
  return o.str();
}

}  // namespace

int cmd_extract(int argc, char** argv) {
  const ExtractOptions e = parse_extract(argc, argv);
  const WatermarkParams& p = e.params;
  if (e.reference) return extract_with_reference(e.in, *e.reference, p, e.keys, e.expected, e.read, e.as_json);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<int> opposites;
  ReadReport report;
  ReadOptions ro = e.read;
  if (!ro.report) ro.report = &report;
  Mesh mesh = read_keeping_opposites(e.in, ro, opposites);
  std::vector<int> component;
  int components = 1;
  Hierarchy h;
  std::string weld_note;
  try {
    h = analyse_for_extraction(mesh, e, std::move(opposites), component, components);
  } catch (const NotSemiregularError&) {
    // A quantised file (Draco, a coarse grid) can put two vertices of the mesh at one position: welding them,
    // which mends the seams of glTF and OBJ files, then breaks the connectivity the marks are read on. The
    // copies read apart are tried before giving up.
    if (!ro.weld || ro.report->welded_copies == 0) throw;
    ReadOptions apart = ro;
    apart.weld = false;
    std::vector<int> opp;
    Mesh unwelded = read_keeping_opposites(e.in, apart, opp);
    component.clear();
    h = analyse_for_extraction(unwelded, e, std::move(opp), component, components);
    weld_note = std::to_string(ro.report->welded_copies) +
                " vertices share a position with another (a quantised file): read apart, as --no-weld does, since "
                "welding them broke the semiregular connectivity";
    mesh = std::move(unwelded);
  }
  Progress& progress = command_progress();
  progress.phase("extracting");
  progress.set_range(0.2, 1);
  const Extraction x = extract_at_any_level(h, e.keys, p, p.robust_bits, e.expected, progress);
  progress.set_range(0, 1);
  json j = report::extraction_json(x, p.robust_bits);
  j["input"] = e.in;
  j["levels"] = x.levels;
  j["levels_tried"] = x.levels_tried;
  j["levels_analysed"] = h.num_levels();
  if (!component.empty())
    j["component"] = {{"vertices", component.size()}, {"components", components}, {"of_vertices", mesh.num_vertices()}};
  const bool robust_read = x.robust && x.robust->checked && x.robust->intact;
  const bool hc_read = x.high_capacity && x.high_capacity->payload.intact;
  j["found"] = robust_read || hc_read;
  j["time_ms"] = ms_since(t0);
  if (!weld_note.empty()) j["read_note"] = weld_note;
  print(e.as_json ? j.dump(2) + "\n"
                  : (weld_note.empty() ? std::string() : "note: " + weld_note + "\n") +
                        extraction_text(e, x, j, h.num_levels(), component, components, mesh.num_vertices()));
  return 0;
}

int cmd_verify(int argc, char** argv) {
  Args args(argc, argv, 2, {"json", "triangulate", "binary", "soft-decoding", "hard-decoding", "paper"});
  if (args.positionals().size() != 1) throw usage_error("verify");
  const std::string in = args.positionals()[0];
  const bool as_json = args.flag("json");
  WatermarkParams p = parse_params(args);
  const Keys keys = parse_key(args);
  const auto map = args.get("map");
  const ReadOptions ro = read_options(args);
  WriteOptions wo;
  wo.binary = args.flag("binary");
  args.finish();
  std::vector<int> opposites;
  const Mesh mesh = read_keeping_opposites(in, ro, opposites);
  const FragileVerification v = authenticate_fragile(mesh, in, keys, p, std::move(opposites));
  if (map) {
    if (same_file(*map, in)) throw Error(*map + ": refusing to overwrite the input file");
    Mesh colored = mesh;
    colored.colors.resize(mesh.points.size());
    for (size_t i = 0; i < mesh.points.size(); ++i)  // valid white, invalid red (Fig. 12), structure lost blue
      colored.colors[i] = !v.vertex_lost.empty() && v.vertex_lost[i] ? std::array<std::uint8_t, 3>{60, 90, 220}
                          : v.vertex_valid[i]                        ? std::array<std::uint8_t, 3>{255, 255, 255}
                                                                     : std::array<std::uint8_t, 3>{255, 0, 0};
    write_mesh(colored, *map, wo);
  }
  if (as_json) {
    json j = {{"input", in}, {"fragile", report::fragile_json(v, true)}};
    if (map) j["map"] = *map;
    print(j.dump(2) + "\n");
    return 0;
  }
  std::ostringstream o;
  o << in << ": " << v.valid_vertices << " valid, " << v.invalid_vertices << " invalid";
  if (v.partial) o << ", " << v.structure_lost_vertices << " structure lost";
  o << " vertices (" << v.invalid_edges << " of " << v.valid_edges + v.invalid_edges << " level-1 edges invalid)\n";
  if (v.partial)
    o << "  the mesh is not semiregular everywhere: the intact 1-to-4 groups were authenticated, the rest has lost "
         "its structure (it was edited, cut or re-triangulated)\n";
  if (!v.found)
    o << "  no fragile mark with this key reads here: " << v.valid_edges << " of " << v.valid_edges + v.invalid_edges
      << " level-1 edges read their symbol, what a wrong key, a mesh never marked with --fragile, or a change of the "
         "whole surface gives\n";
  else
    o << "  made for: " << report::tolerance_text(v.steps) << "; steps "
    << (v.steps_source == "parameters" ? "from the parameters"
        : v.steps_source == "derived"
            ? "derived from this mesh (" + std::to_string(v.candidates) + (v.candidates == 1 ? " candidate" : " candidates") +
                  " tried; --params is exact)"
        : v.steps_source == "class"
            ? "found by trying every tolerance class an embedding can make (" + std::to_string(v.candidates) +
                  " candidates tried; --params is exact)"
                                       : "of the " + v.steps_source + " scheme")
    << "\n";
  if (map) o << "  authentication map written to " << *map << "\n";
  print(o.str());
  return 0;
}

}  // namespace hwm::cli
