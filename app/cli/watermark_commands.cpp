// hwm embed / extract / verify (Sections IV to VI): thin wrappers over watermark/schemes.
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

int cmd_embed(int argc, char** argv) {
  Args args(argc, argv, 2, {"json", "fragile", "triangulate", "binary", "soft-decoding", "hard-decoding", "paper",
                            "recompute-normals"});
  if (args.positionals().size() != 2)
    throw usage_error("embed");
  const std::string in = args.positionals()[0], out = args.positionals()[1];
  const bool as_json = args.flag("json");
  WatermarkParams p = parse_params(args);
  const Keys keys = parse_key(args);
  EmbedRequest req;
  const auto rhex = args.get("robust"), rtext = args.get("robust-text");
  if (rhex && rtext) throw InvalidParameter("give either --robust or --robust-text, not both");
  // Outside the paper's scheme the robust payload travels in its frame, which says its length and whether it
  // is text (payload.h); --paper embeds the bits as they are, as the paper's tables need (set_robust_payload).
  std::optional<Bits> robust_payload;
  // A malformed payload is the caller's mistake, as a value out of range: exit 2, named by its option.
  const std::string payload_option = rtext ? "--robust-text" : "--robust";
  try {
    if (rhex) robust_payload = bits_from_hex(*rhex);
    if (rtext) {
      if (rtext->empty()) throw ParameterError("it is empty");
      robust_payload = bits_from_text(*rtext);
    }
    if (robust_payload) set_robust_payload(req, *robust_payload, rtext ? RobustKind::kText : RobustKind::kHex, p.robust);
  } catch (const InvalidParameter&) {
    throw;
  } catch (const ParameterError& e) {
    throw InvalidParameter(payload_option + ": " + e.what());
  }
  const auto htext = args.get("hc-text"), hfile = args.get("hc-file");
  if (htext && hfile) throw InvalidParameter("give either --hc-text or --hc-file, not both");
  if (htext) req.high_capacity = std::vector<std::uint8_t>(htext->begin(), htext->end());
  if (hfile) {
    std::ifstream f(*hfile, std::ios::binary);
    if (!f) throw ParameterError(*hfile + ": cannot read the high-capacity payload file");
    req.high_capacity = std::vector<std::uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  }
  req.fragile = args.flag("fragile");
  const auto save_params = args.get("save-params");
  const ReadOptions ro = read_options(args);
  WriteOptions wo;
  wo.binary = args.flag("binary");
  wo.precision = p.precision;
  AssetWriteOptions awo;
  awo.precision = p.precision;
  awo.draco_bits = args.integer("draco-bits", 0);
  // Normals are kept by default: the marks move vertices far less than shading shows, and recomputed
  // normals would replace authored ones (hard edges, normals baked for a normal map).
  awo.recompute_normals = args.flag("recompute-normals");
  if (awo.draco_bits < 0 || awo.draco_bits > 30) throw InvalidParameter("--draco-bits must be between 1 and 30");
  args.finish();
  if (!req.robust && !req.high_capacity && !req.fragile)
    throw ParameterError("nothing to embed: give --robust/--robust-text, --hc-text/--hc-file and/or --fragile");
  if (same_file(out, in)) throw Error(out + ": refusing to overwrite the input file; choose another output");

  const auto t0 = std::chrono::steady_clock::now();
  // The analysis takes the first fifth of the progress bar, the marks the rest.
  Progress& progress = command_progress();
  progress.phase("analysing");
  progress.set_range(0, 0.2);
  ReadOptions parse_only = ro;
  parse_only.validate = false;
  // The file is kept (mesh_asset.h): an output of the input's format gets everything but the positions
  // byte for byte (UVs, normals, materials, seams: the marked position goes to every copy of a vertex).
  MeshAsset asset;
  Mesh mesh = read_input_asset(in, parse_only, asset);
  const bool keep_file = asset.keeps(out, wo.binary);
  if (awo.draco_bits > 0 && !keep_file)
    throw InvalidParameter("--draco-bits: only a glTF output (.glb, .gltf) of a glTF input can be Draco-compressed");
  if (awo.recompute_normals && !(keep_file && (asset.extension == ".glb" || asset.extension == ".gltf")))
    throw InvalidParameter("--recompute-normals: only a glTF output of a glTF input has its NORMAL recomputed (an OBJ's vn "
                           "and a PLY's nx, ny, nz are kept as they are)");
  std::vector<std::string> notes;
  if (awo.draco_bits > 0 && (req.high_capacity || req.fragile))
    notes.push_back("--draco-bits " + std::to_string(awo.draco_bits) + " quantizes the positions: the robust mark survives it, "
                    "the high-capacity and fragile marks do not (write without --draco-bits to keep them)");
  // The input is checked as read_mesh would have; the analysis starts on its half-edges while the vertices
  // are checked. The points and faces move into the hierarchy, which gives them to the output.
  Hierarchy h;
  const auto analyse = [&](std::vector<int> opposites) {
    h = analyze_semiregular(std::move(mesh), in, 1, analysis_options(p), progress, std::move(opposites));
  };
  if (ro.validate) {
    std::vector<int> outgoing;
    validate_mesh(mesh, in, analyse, &outgoing);
    h.outgoing = std::move(outgoing);  // level 0's, which the smoothed primitive would derive again
  } else {
    analyse({});
  }
  // Max levels automatic (no --max-levels): the coarsest level with room for the payloads, as the viewer
  // chooses it (the bundled bunny's coarsest level has 12 edges, too few for 64 robust bits; level 4 has 192).
  const int analysed_levels = h.num_levels();
  const bool levels_chosen = p.max_levels < 0 && (req.robust || req.high_capacity);
  if (levels_chosen) {
    if (const std::string why = no_level_fits(h, req, p); !why.empty()) throw ParameterError(in + ": " + why);
    const int J = automatic_levels(h, req, p);
    h.truncate(J);
    p.max_levels = J;
  }
  // The start of the output's face section (the faces do not change) is formatted while the coarser levels
  // are marked, which leaves a core idle: up to a million faces (about 24 MB), so that a large mesh does not
  // hold its whole face text; a path that write_mesh refuses is reported where it always was, by the writer.
  FormattedFaces faces_ahead;
  bool ahead = false;
  const auto format_face_section = [&] {
    constexpr size_t kAheadFaces = size_t{1} << 20;
    const std::span<const Tri> faces(h.levels[0].faces);
    try {
      faces_ahead = format_faces(faces.first(std::min(faces.size(), kAheadFaces)), out, wo);
      ahead = true;
    } catch (const Error&) {
    }
  };
  // The output is written as soon as the marked points are final and synced while the displacement fields
  // (which the command prints the summaries of) are worked out; the fields are freed unread.
  double embed_ms = 0;
  bool written = false;
  Capacities cap;  // counts of the connectivity, worked out beside the fields too
  std::unique_ptr<MeshFileWriter> file;
  std::unique_ptr<AssetFileWriter> asset_file;
  if (!keep_file)
    if (const std::string n = asset.lost_note(out); !n.empty()) notes.push_back(n);
  const auto write_output = [&](const Hierarchy& marked, const EmbedReport& so_far) -> std::function<void()> {
    embed_ms = ms_since(t0);
    // A point that no representable position lets keep its mark would read as tampering in the file
    // itself: nothing is written, and the command says why below.
    if (!(so_far.unrepresentable > 0 && p.precision > 0)) {
      if (CommandContext* c = command_context()) c->output = Mesh{marked.levels[0].points, marked.levels[0].faces, mesh.colors};
      if (memory_output(out))
        written = true;
      else if (keep_file)
        asset_file = std::make_unique<AssetFileWriter>(asset, marked.levels[0].points, out, awo, &notes);
      else
        file = std::make_unique<MeshFileWriter>(MeshView(marked.levels[0].points, marked.levels[0].faces, mesh.colors),
                                                out, wo, ahead ? &faces_ahead : nullptr);
    }
    std::string().swap(faces_ahead.text);
    return [&] {
      if (file) {
        file->commit();
        written = true;
      }
      if (asset_file) {
        asset_file->commit();
        written = true;
      }
      cap = capacities(h, p);
    };
  };
  progress.phase("marking");
  progress.set_range(0.2, 1);
  EmbedReport r = embed_watermarks(h, req, keys, p, progress, write_output, format_face_section);
  progress.set_range(0, 1);
  for (std::vector<double>* f : {&r.robust_field, &r.hc_field, &r.fragile_field, &r.total_field}) std::vector<double>().swap(*f);
  if (r.unrepresentable > 0 && p.precision > 0)
    throw Error(out + ": " + std::to_string(r.unrepresentable) + " points cannot keep their mark at --precision " +
                std::to_string(p.precision) + "; nothing written: use --precision " +
                std::to_string(p.precision + 1) + " or more, or --storage digits:" + std::to_string(p.precision) +
                " (the fragile mark then tolerates the rounding)");
  if (!written) throw Error(out + ": internal: the marked mesh was not written");
  if (save_params) {
    if (req.robust && !req.robust_framed) p.robust_bits = static_cast<int>(req.robust->size());
    write_file_atomically(*save_params, saved_params_json(p, req.fragile ? &r.fragile_steps : nullptr).dump(2) + "\n");
  }

  // The marks asked for (report/reports.h), with what only the command knows: the files, how J came about
  // (chosen for the payloads among the levels the analysis found, or as --max-levels asked), the payload.
  json j = report::embed_json(r);
  if (!req.robust) j.erase("robust");
  if (!req.high_capacity) j.erase("high_capacity");
  if (!req.fragile) j.erase("fragile");
  j["input"] = in;
  j["output"] = out;
  j["levels_chosen"] = levels_chosen ? "automatic" : "given";
  j["levels_analysed"] = analysed_levels;
  j["time_ms"] = embed_ms;
  j["capacity"] = {{"robust_edges", cap.robust_edges},
                   {"high_capacity_bits", cap.hc_bits >= 0 ? json(cap.hc_bits) : json(nullptr)},
                   {"high_capacity_level", cap.hc_level >= 0 ? json(cap.hc_level) : json(nullptr)},
                   {"fragile_edges", cap.fragile_edges}};
  if (req.robust) {
    json& rj = j["robust"];
    rj["bits"] = bits_to_hex(*robust_payload);
    rj["payload_bits"] = robust_payload->size();
    rj["frame_bits"] = req.robust_framed ? json(r.robust_bits) : json(nullptr);
    rj["kind"] = rtext ? "text" : "hex";
    if (rtext) rj["text"] = *rtext;
  }
  j["precision"] = p.precision;
  j["unrepresentable_points"] = r.unrepresentable;
  // The file kept (mesh_asset.h): whether the output is the input with only its positions changed, the
  // copies of seam vertices that took their surface vertex's mark, and what the writing changed or lost.
  j["file_kept"] = keep_file;
  j["welded_copies"] = asset.welded_copies;
  j["notes"] = notes;
  if (as_json) {
    print(j.dump(2) + "\n");
    return 0;
  }
  std::ostringstream o;
  o << "embedded into " << out << " (J = " << r.levels << ", " << embed_ms << " ms)\n";
  if (levels_chosen && r.levels < analysed_levels)
    o << "  levels: J = " << r.levels << " of " << analysed_levels
      << ", the coarsest with room for the payloads (extraction finds it by itself; --max-levels forces one)\n";
  o << "  capacity: robust " << cap.robust_edges << " edges, high-capacity "
    << (cap.hc_bits >= 0 ? std::to_string(cap.hc_bits) + " bits at level " + std::to_string(cap.hc_level)
                         : "none (" + cap.hc_problem + ")")
    << ", fragile " << cap.fragile_edges << " edges\n";
  if (req.robust)
    o << "  robust: " << (rtext ? "text \"" + *rtext + "\", " : "") << robust_payload->size() << " bits"
      << (req.robust_framed ? " in a frame of " + std::to_string(r.robust_bits) : std::string()) << " x "
      << r.robust_repetitions << " repetitions on " << r.robust_edges
      << " edges, Delta_rob " << r.robust_delta << ", displacement max " << r.robust_displacement.max << " mean "
      << r.robust_displacement.mean << "\n";
  if (req.high_capacity)
    o << "  high-capacity: level " << r.hc_level << ", " << r.hc_used_bits << " of " << r.hc_capacity_bits
      << " bits (" << r.hc_groups_used << " groups of " << r.hc_group << "), displacement max "
      << r.hc_displacement.max << " mean " << r.hc_displacement.mean << "\n";
  if (req.fragile) {
    o << "  fragile: " << r.fragile_edges << " edges, ";
    if (!r.fragile_steps.tolerant())
      o << "Delta_theta " << r.fragile_steps.delta_theta << " deg, Delta_r " << r.fragile_steps.delta_r << ", ";
    o << "displacement max " << r.fragile_displacement.max << " mean " << r.fragile_displacement.mean << "\n"
      << "  fragile tolerance: " << report::tolerance_text(r.fragile_steps) << "\n";
  }
  o << "  all marks: displacement max " << r.total_displacement.max << " mean " << r.total_displacement.mean << "\n";
  if (keep_file)
    o << "  file: " << (asset.extension == ".obj" || asset.extension == ".ply" ? "every byte but the coordinates" : "every accessor but POSITION, the indices, materials and images")
      << " kept from " << in
      << (asset.welded_copies > 0 ? "; " + std::to_string(asset.welded_copies) + " copies of seam vertices carry their vertex's mark" : std::string())
      << "\n";
  for (const std::string& n : notes) o << "  note: " << n << "\n";
  for (const std::string& w : embed_warnings(r)) o << "  warning: " << w << "\n";
  print(o.str());
  return 0;
}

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
    << "% of the diagonal, overlap " << r.overlap * 100 << "%\n";
  if (!r.symmetries.empty())
    o << "  symmetry: the reference nearly maps onto itself under " << r.symmetries.size() << " rotation"
      << (r.symmetries.size() == 1 ? "" : "s") << "; " << x.poses_read << " of " << r.alternatives.size() + 1
      << " candidate poses read" << (x.pose > 0 ? ", the mark found at pose " + std::to_string(x.pose) : std::string()) << "\n";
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

int cmd_extract(int argc, char** argv) {
  Args args(argc, argv, 2, {"json", "triangulate", "soft-decoding", "hard-decoding", "paper"});
  if (args.positionals().size() != 1) throw usage_error("extract");
  const std::string in = args.positionals()[0];
  const bool as_json = args.flag("json");
  WatermarkParams p = parse_params(args);
  const Keys keys = parse_key(args);
  std::optional<Bits> expected;
  // The robust payload is read in its frame (its length and kind from its header), except under --paper or
  // with --robust-bits, which read that many bits as the paper's scheme embeds them (or an older output).
  const bool unframed = args.has("robust-bits") || is_paper_mode(p.robust);
  if (const auto e = args.get("expect-robust")) {
    try {
      expected = bits_from_hex(*e);
    } catch (const ParameterError& ex) {
      throw InvalidParameter(std::string("--expect-robust: ") + ex.what());
    }
    if (!args.has("robust-bits")) p.robust_bits = static_cast<int>(expected->size());
  }
  if (!unframed) p.robust_bits = 0;
  const ReadOptions ro = read_options(args);
  const auto reference = args.get("reference");
  args.finish();
  if (reference) return extract_with_reference(in, *reference, p, keys, expected, ro, as_json);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<int> opposites;
  const Mesh mesh = read_keeping_opposites(in, ro, opposites);
  Progress& progress = command_progress();
  progress.phase("analysing");
  progress.set_range(0, 0.2);
  Hierarchy h = analyze(mesh, analysis_options(p), progress, std::move(opposites));
  progress.phase("extracting");
  progress.set_range(0.2, 1);
  // A file that holds the marked model beside other parts (a scene merged by another tool): its largest
  // semiregular component is read.
  std::vector<int> component;
  int components = 1;
  if (h.num_levels() < 1) {
    Hierarchy part = analyze_largest_component(mesh, analysis_options(p), component, components);
    if (part.num_levels() >= 1) h = std::move(part);
  }
  if (h.num_levels() < 1)
    throw NotSemiregularError(in + ": the mesh lost its semiregular structure (or never had it), nothing can be extracted (" +
                              h.stop_reason + (components > 1 ? "; none of its " + std::to_string(components) +
                                                                    " components is semiregular either" : std::string()) + ")");
  const Extraction x = extract_at_any_level(h, keys, p, p.robust_bits, expected, progress);
  progress.set_range(0, 1);
  json j = report::extraction_json(x, p.robust_bits);
  j["input"] = in;
  j["levels"] = x.levels;
  j["levels_tried"] = x.levels_tried;
  j["levels_analysed"] = h.num_levels();
  if (!component.empty())
    j["component"] = {{"vertices", component.size()}, {"components", components}, {"of_vertices", mesh.num_vertices()}};
  const bool robust_read = x.robust && x.robust->checked && x.robust->intact;
  const bool hc_read = x.high_capacity && x.high_capacity->payload.intact;
  j["found"] = robust_read || hc_read;
  const FragileVerification& v = x.fragile;
  j["time_ms"] = ms_since(t0);
  if (as_json) {
    print(j.dump(2) + "\n");
    return 0;
  }
  std::ostringstream o;
  // Where no J reads a mark, the deepest reading's fields are noise: say so instead of quoting them.
  const bool searched = p.max_levels < 0 && x.levels_tried > 1;
  const bool none_found = searched && !robust_read && !hc_read;
  const std::string where = none_found ? "at any J from " + std::to_string(h.num_levels()) + " to 1"
                                       : "at J = " + std::to_string(x.levels);
  o << in << " (J = " << x.levels;
  if (searched && !none_found) o << ", found after reading " << x.levels_tried << " of the " << h.num_levels() << " levels";
  if (none_found) o << "; " << x.levels_tried << " levels read, no mark found with this key";
  o << ")\n";
  if (!component.empty())
    o << "  read on the largest semiregular component: " << component.size() << " of " << mesh.num_vertices()
      << " vertices (the file holds " << components << " components)\n";
  if (none_found) {
    o << "  robust: no robust mark found with this key " << where;
    if (x.robust && x.robust->checked) o << " (" << x.robust->hypotheses << " hypotheses, none verifies)";
    o << "\n";
  } else if (j["robust"].contains("error")) o << "  robust: " << j["robust"]["error"].get<std::string>() << "\n";
  else if (!expected && x.robust->checked && !x.robust->intact) {
    // A payload with a check that does not verify is no reading: its bits are noise.
    o << "  robust: no robust mark found with this key " << where << " (" << x.robust->hypotheses
      << " hypotheses, none verifies)\n";
  } else {
    o << "  robust: " << j["robust"]["bits"].get<std::string>();
    if (expected) o << "  correlation " << j["robust"]["correlation"].get<double>() << ", BER " << j["robust"]["ber"].get<double>();
    const json& intact = j["robust"]["intact"];
    if (!intact.is_null()) o << (intact.get<bool>() ? "  intact" : "  not intact");
    if (j["robust"].contains("text")) o << ", as text: " << j["robust"]["text"].get<std::string>();
    if (x.robust->smoothing_undone > 0)
      o << " (after undoing " << x.robust->smoothing_undone << " smoothing iterations)";
    o << "\n";
  }
  const json& hc = j["high_capacity"];
  if (hc.contains("error")) o << "  high-capacity: " << hc["error"].get<std::string>() << "\n";
  else if (hc["intact"].get<bool>())
    o << "  high-capacity: intact, " << hc["bytes"].get<size_t>() << " bytes"
      << (hc.contains("text") ? ": " + hc["text"].get<std::string>() : "") << "\n";
  else if (none_found) o << "  high-capacity: no high-capacity mark with this key " << where << "\n";
  else {
    // A length field that exceeds the capacity is what any unmarked level or wrong key reads: no mark. A
    // plausible length whose checksum fails is a mark that was damaged (or a one in 2^32 coincidence).
    const std::string problem = hc["problem"].get<std::string>();
    if (problem == "checksum mismatch")
      o << "  high-capacity: a high-capacity frame " << where << " whose keyed checksum does not match: damaged, not "
        << "intact\n";
    else
      o << "  high-capacity: no high-capacity mark with this key " << where << "\n";
  }
  o << "  fragile: " << v.valid_vertices << " valid, " << v.invalid_vertices << " invalid vertices"
    << (v.found ? "" : " (no fragile mark with this key reads here)") << "\n";
  print(o.str());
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
