// hwm embed IN OUT --key K ...: the three marks (Sections IV to VI) into a file. Read as a short sequence of
// steps: parse the options, read and analyse the input (choosing J for the payloads), embed with the output
// written as soon as its points are final, then report.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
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
#include "report/reports.h"
#include "schemes/hierarchical.h"
#include "schemes/robust_coding.h"

namespace hwm::cli {

namespace {

using json = nlohmann::json;

// What `hwm embed` was asked: the files, the marks, how to write them.
struct EmbedOptions {
  std::string in, out;
  bool as_json = false;
  WatermarkParams params;
  Keys keys;
  EmbedRequest req;
  std::optional<Bits> robust_payload;
  std::optional<std::string> robust_text;  // --robust-text
  std::optional<std::string> save_params;
  ReadOptions read;
  WriteOptions write;
  AssetWriteOptions asset_write;
};

// --robust or --robust-text into the request. Outside the paper's scheme the robust payload travels in its
// frame, which says its length and whether it is text (payload.h); --paper embeds the bits as they are, as the
// paper's tables need (set_robust_payload). A malformed payload is the caller's mistake, as a value out of
// range: exit 2, named by its option.
void parse_robust_payload(Args& args, EmbedOptions& e) {
  const auto rhex = args.get("robust");
  e.robust_text = args.get("robust-text");
  if (rhex && e.robust_text) throw InvalidParameter("give either --robust or --robust-text, not both");
  const std::string payload_option = e.robust_text ? "--robust-text" : "--robust";
  try {
    if (rhex) e.robust_payload = bits_from_hex(*rhex);
    if (e.robust_text) {
      if (e.robust_text->empty()) throw ParameterError("it is empty");
      e.robust_payload = bits_from_text(*e.robust_text);
    }
    if (e.robust_payload)
      set_robust_payload(e.req, *e.robust_payload, e.robust_text ? RobustKind::kText : RobustKind::kHex, e.params.robust);
  } catch (const InvalidParameter&) {
    throw;
  } catch (const ParameterError& err) {
    throw InvalidParameter(payload_option + ": " + err.what());
  }
}

// --hc-text or --hc-file into the request.
void parse_high_capacity_payload(Args& args, EmbedOptions& e) {
  const auto htext = args.get("hc-text"), hfile = args.get("hc-file");
  if (htext && hfile) throw InvalidParameter("give either --hc-text or --hc-file, not both");
  if (htext) e.req.high_capacity = std::vector<std::uint8_t>(htext->begin(), htext->end());
  if (hfile) {
    std::ifstream f(*hfile, std::ios::binary);
    if (!f) throw ParameterError(*hfile + ": cannot read the high-capacity payload file");
    e.req.high_capacity = std::vector<std::uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  }
}

EmbedOptions parse_embed(int argc, char** argv) {
  Args args(argc, argv, 2, {"json", "fragile", "triangulate", "binary", "soft-decoding", "hard-decoding", "paper",
                            "recompute-normals"});
  if (args.positionals().size() != 2) throw usage_error("embed");
  EmbedOptions e;
  e.in = args.positionals()[0], e.out = args.positionals()[1];
  e.as_json = args.flag("json");
  e.params = parse_params(args);
  e.keys = parse_key(args);
  parse_robust_payload(args, e);
  parse_high_capacity_payload(args, e);
  e.req.fragile = args.flag("fragile");
  e.save_params = args.get("save-params");
  e.read = read_options(args);
  e.write.binary = args.flag("binary");
  e.write.precision = e.params.precision;
  e.asset_write.precision = e.params.precision;
  e.asset_write.draco_bits = args.integer("draco-bits", 0);
  // Normals are kept by default: the marks move vertices far less than shading shows, and recomputed
  // normals would replace authored ones (hard edges, normals baked for a normal map).
  e.asset_write.recompute_normals = args.flag("recompute-normals");
  if (e.asset_write.draco_bits < 0 || e.asset_write.draco_bits > 30)
    throw InvalidParameter("--draco-bits must be between 1 and 30");
  args.finish();
  if (!e.req.robust && !e.req.high_capacity && !e.req.fragile)
    throw ParameterError("nothing to embed: give --robust/--robust-text, --hc-text/--hc-file and/or --fragile");
  if (same_file(e.out, e.in)) throw Error(e.out + ": refusing to overwrite the input file; choose another output");
  return e;
}

// The input as read and analysed, with what the output keeps of its file.
struct AnalysedInput {
  MeshAsset asset;
  Mesh mesh;  // its points and faces moved into `h`; its colours stay
  Hierarchy h;
  bool keep_file = false;      // the output is the input's file with only its positions changed
  int analysed_levels = 0;     // the levels the analysis found
  bool levels_chosen = false;  // J chosen for the payloads (no --max-levels)
  std::vector<std::string> notes;
};

// Reads the input, keeping its file (mesh_asset.h): an output of the input's format gets everything but the
// positions byte for byte (UVs, normals, materials, seams: the marked position goes to every copy of a
// vertex). The input is checked as read_mesh would have; the analysis starts on its half-edges while the
// vertices are checked. The points and faces move into the hierarchy, which gives them to the output.
AnalysedInput read_and_analyse(EmbedOptions& e, Progress& progress) {
  AnalysedInput a;
  ReadOptions parse_only = e.read;
  parse_only.validate = false;
  a.mesh = read_input_asset(e.in, parse_only, a.asset);
  a.keep_file = a.asset.keeps(e.out, e.write.binary);
  const AssetWriteOptions& awo = e.asset_write;
  if (awo.draco_bits > 0 && !a.keep_file)
    throw InvalidParameter("--draco-bits: only a glTF output (.glb, .gltf) of a glTF input can be Draco-compressed");
  if (awo.recompute_normals && !(a.keep_file && (a.asset.extension == ".glb" || a.asset.extension == ".gltf")))
    throw InvalidParameter("--recompute-normals: only a glTF output of a glTF input has its NORMAL recomputed (an OBJ's vn "
                           "and a PLY's nx, ny, nz are kept as they are)");
  const bool paper_hc = e.req.high_capacity && e.params.hc.scheme == HighCapacityOptions::Scheme::kPaper;
  if (awo.draco_bits > 0 && (paper_hc || e.req.fragile))
    a.notes.push_back("--draco-bits " + std::to_string(awo.draco_bits) + " quantizes the positions: the robust mark survives it" +
                      (e.req.high_capacity && !paper_hc ? ", the coded high-capacity mark as far as its report says" : "") +
                      ", " + (paper_hc ? std::string("the paper's high-capacity mark") : std::string("")) +
                      (paper_hc && e.req.fragile ? " and " : "") + (e.req.fragile ? "the fragile mark" : "") +
                      " not (write without --draco-bits to keep " + (paper_hc && e.req.fragile ? "them" : "it") + ")");
  const auto analyse = [&](std::vector<int> opposites) {
    a.h = analyze_semiregular(std::move(a.mesh), e.in, 1, analysis_options(e.params), progress, std::move(opposites));
  };
  if (e.read.validate) {
    std::vector<int> outgoing;
    validate_mesh(a.mesh, e.in, analyse, &outgoing);
    a.h.outgoing = std::move(outgoing);  // level 0's, which the smoothed primitive would derive again
  } else {
    analyse({});
  }
  // Max levels automatic (no --max-levels): the coarsest level with room for the payloads, as the viewer
  // chooses it (the bundled bunny's coarsest level has 12 edges, too few for 64 robust bits; level 4 has 192).
  a.analysed_levels = a.h.num_levels();
  a.levels_chosen = e.params.max_levels < 0 && (e.req.robust || e.req.high_capacity);
  if (a.levels_chosen) {
    if (const std::string why = no_level_fits(a.h, e.req, e.params); !why.empty()) throw ParameterError(e.in + ": " + why);
    const int J = automatic_levels(a.h, e.req, e.params);
    a.h.truncate(J);
    e.params.max_levels = J;
  }
  if (!a.keep_file)
    if (const std::string n = a.asset.lost_note(e.out); !n.empty()) a.notes.push_back(n);
  return a;
}

// The output, written as soon as the marked points are final (embed_watermarks' MarkedCallback) and synced
// while the displacement fields (which the command prints the summaries of) are worked out. The start of its
// face section (the faces do not change) is formatted while the coarser levels are marked, which leaves a core
// idle: up to a million faces (about 24 MB), so that a large mesh does not hold its whole face text; a path
// that write_mesh refuses is reported where it always was, by the writer.
class MarkedOutput {
 public:
  MarkedOutput(const EmbedOptions& e, AnalysedInput& a, std::chrono::steady_clock::time_point t0)
      : e_(e), a_(a), t0_(t0) {}

  // The face section's start, beside the marking of the coarser levels.
  void format_face_section() {
    constexpr size_t kAheadFaces = size_t{1} << 20;
    const std::span<const Tri> faces(a_.h.levels[0].faces);
    try {
      faces_ahead_ = format_faces(faces.first(std::min(faces.size(), kAheadFaces)), e_.out, e_.write);
      ahead_ = true;
    } catch (const Error&) {
    }
  }

  // A point that no representable position lets keep its mark would read as tampering in the file itself:
  // then nothing is written, and the command says why.
  std::function<void()> write(const Hierarchy& marked, const EmbedReport& so_far) {
    embed_ms = ms_since(t0_);
    const WatermarkParams& p = e_.params;
    if (!(so_far.unrepresentable > 0 && p.precision > 0)) {
      const std::vector<Vec3>& points = marked.levels[0].points;
      if (CommandContext* c = command_context()) c->output = Mesh{points, marked.levels[0].faces, a_.mesh.colors};
      if (memory_output(e_.out))
        written = true;
      else if (a_.keep_file)
        asset_file_ = std::make_unique<AssetFileWriter>(a_.asset, points, e_.out, e_.asset_write, &a_.notes);
      else
        file_ = std::make_unique<MeshFileWriter>(MeshView(points, marked.levels[0].faces, a_.mesh.colors), e_.out,
                                                 e_.write, ahead_ ? &faces_ahead_ : nullptr);
    }
    std::string().swap(faces_ahead_.text);
    return [this] {
      if (file_) {
        file_->commit();
        written = true;
      }
      if (asset_file_) {
        asset_file_->commit();
        written = true;
      }
      capacity = capacities(a_.h, e_.params);
    };
  }

  double embed_ms = 0;
  bool written = false;
  Capacities capacity;  // counts of the connectivity, worked out beside the fields too

 private:
  const EmbedOptions& e_;
  AnalysedInput& a_;
  std::chrono::steady_clock::time_point t0_;
  FormattedFaces faces_ahead_;
  bool ahead_ = false;
  std::unique_ptr<MeshFileWriter> file_;
  std::unique_ptr<AssetFileWriter> asset_file_;
};

// The marks asked for (report/reports.h), with what only the command knows: the files, how J came about
// (chosen for the payloads among the levels the analysis found, or as --max-levels asked), the payload.
json embed_command_json(const EmbedOptions& e, const AnalysedInput& a, const EmbedReport& r, const MarkedOutput& o) {
  const Capacities& cap = o.capacity;
  json j = report::embed_json(r);
  if (!e.req.robust) j.erase("robust");
  if (!e.req.high_capacity) j.erase("high_capacity");
  if (!e.req.fragile) j.erase("fragile");
  j["input"] = e.in;
  j["output"] = e.out;
  j["levels_chosen"] = a.levels_chosen ? "automatic" : "given";
  j["levels_analysed"] = a.analysed_levels;
  j["time_ms"] = o.embed_ms;
  j["capacity"] = {{"robust_edges", cap.robust_edges},
                   {"high_capacity_bits", cap.hc_bits >= 0 ? json(cap.hc_bits) : json(nullptr)},
                   {"high_capacity_level", cap.hc_level >= 0 ? json(cap.hc_level) : json(nullptr)},
                   {"fragile_edges", cap.fragile_edges}};
  if (e.req.robust) {
    json& rj = j["robust"];
    rj["bits"] = bits_to_hex(*e.robust_payload);
    rj["payload_bits"] = e.robust_payload->size();
    rj["frame_bits"] = e.req.robust_framed ? json(r.robust_bits) : json(nullptr);
    rj["kind"] = e.robust_text ? "text" : "hex";
    if (e.robust_text) rj["text"] = *e.robust_text;
  }
  j["precision"] = e.params.precision;
  j["unrepresentable_points"] = r.unrepresentable;
  // The file kept (mesh_asset.h): whether the output is the input with only its positions changed, the
  // copies of seam vertices that took their surface vertex's mark, and what the writing changed or lost.
  j["file_kept"] = a.keep_file;
  j["welded_copies"] = a.asset.welded_copies;
  j["notes"] = a.notes;
  for (const std::string& n : embed_notes(r)) j["notes"].push_back(n);
  return j;
}

std::string embed_command_text(const EmbedOptions& e, const AnalysedInput& a, const EmbedReport& r, const MarkedOutput& out) {
  const Capacities& cap = out.capacity;
  const EmbedRequest& req = e.req;
  std::ostringstream o;
  o << "embedded into " << e.out << " (J = " << r.levels << ", " << out.embed_ms << " ms)\n";
  if (a.levels_chosen && r.levels < a.analysed_levels)
    o << "  levels: J = " << r.levels << " of " << a.analysed_levels
      << ", the coarsest with room for the payloads (extraction finds it by itself; --max-levels forces one)\n";
  o << "  capacity: robust " << cap.robust_edges << " edges, high-capacity "
    << (cap.hc_bits >= 0 ? std::to_string(cap.hc_bits) + " bits at level " + std::to_string(cap.hc_level)
                         : "none (" + cap.hc_problem + ")")
    << ", fragile " << cap.fragile_edges << " edges\n";
  if (req.robust)
    o << "  robust: " << (e.robust_text ? "text \"" + *e.robust_text + "\", " : "") << e.robust_payload->size() << " bits"
      << (req.robust_framed ? " in a frame of " + std::to_string(r.robust_bits) : std::string()) << " x "
      << r.robust_repetitions << " repetitions on " << r.robust_edges
      << " edges, Delta_rob " << r.robust_delta << ", displacement max " << r.robust_displacement.max << " mean "
      << r.robust_displacement.mean << "\n";
  if (req.high_capacity && r.hc.scheme == HighCapacityOptions::Scheme::kPaper)
    o << "  high-capacity (paper): level " << r.hc_level << ", " << r.hc_used_bits << " of " << r.hc_capacity_bits
      << " bits (" << r.hc_groups_used << (r.hc_groups_used == 1 ? " group of " : " groups of ") << r.hc_group
      << "), displacement max "
      << r.hc_displacement.max << " mean " << r.hc_displacement.mean << "\n";
  if (req.high_capacity && r.hc.scheme == HighCapacityOptions::Scheme::kCoded) {
    const CodedSurvival& s = r.hc.survives;
    o << "  high-capacity: level " << r.hc_level << ", " << r.hc_used_bits / 8 << " of " << r.hc_capacity_bits / 8
      << " bytes, " << r.hc.symbol_bits << "-bit symbols, "
      << r.hc.copies << (r.hc.copies == 1 ? " copy" : " copies") << " on " << r.hc.coefficients
      << " edges; made to survive noise of " << s.noise_fraction * 100 << "% and "
      << (s.quantize_bits > 0 ? std::to_string(s.quantize_bits) + "-bit quantisation" : std::string("no quantisation"))
      << " (docs/high_capacity.md), displacement max " << r.hc_displacement.max << " mean " << r.hc_displacement.mean
      << "\n";
  }
  if (req.fragile) {
    o << "  fragile: " << r.fragile_edges << " edges, ";
    if (!r.fragile_steps.tolerant())
      o << "Delta_theta " << r.fragile_steps.delta_theta << " deg, Delta_r " << r.fragile_steps.delta_r << ", ";
    o << "displacement max " << r.fragile_displacement.max << " mean " << r.fragile_displacement.mean << "\n"
      << "  fragile tolerance: " << report::tolerance_text(r.fragile_steps) << "\n";
  }
  o << "  all marks: displacement max " << r.total_displacement.max << " mean " << r.total_displacement.mean << "\n";
  if (a.keep_file)
    o << "  file: "
      << (a.asset.extension == ".obj" || a.asset.extension == ".ply" ? "every byte but the coordinates"
                                                                       : "every accessor but POSITION, the indices, materials and images")
      << " kept from " << e.in
      << (a.asset.welded_copies > 0
              ? "; " + std::to_string(a.asset.welded_copies) + " copies of seam vertices carry their vertex's mark"
              : std::string())
      << "\n";
  for (const std::string& n : a.notes) o << "  note: " << n << "\n";
  for (const std::string& n : embed_notes(r)) o << "  note: " << n << "\n";
  for (const std::string& w : embed_warnings(r)) o << "  warning: " << w << "\n";
  return o.str();
}

}  // namespace

int cmd_embed(int argc, char** argv) {
  EmbedOptions e = parse_embed(argc, argv);
  const auto t0 = std::chrono::steady_clock::now();
  // The analysis takes the first fifth of the progress bar, the marks the rest.
  Progress& progress = command_progress();
  progress.phase("analysing");
  progress.set_range(0, 0.2);
  AnalysedInput a = read_and_analyse(e, progress);
  MarkedOutput output(e, a, t0);
  progress.phase("marking");
  progress.set_range(0.2, 1);
  EmbedReport r = embed_watermarks(
      a.h, e.req, e.keys, e.params, progress,
      [&](const Hierarchy& marked, const EmbedReport& so_far) { return output.write(marked, so_far); },
      [&] { output.format_face_section(); });
  progress.set_range(0, 1);
  for (std::vector<double>* f : {&r.robust_field, &r.hc_field, &r.fragile_field, &r.total_field}) std::vector<double>().swap(*f);
  const int precision = e.params.precision;
  if (r.unrepresentable > 0 && precision > 0)
    throw Error(e.out + ": " + std::to_string(r.unrepresentable) + " points cannot keep their mark at --precision " +
                std::to_string(precision) + "; nothing written: use --precision " + std::to_string(precision + 1) +
                " or more, or --storage digits:" + std::to_string(precision) +
                " (the fragile mark then tolerates the rounding)");
  if (!output.written) throw Error(e.out + ": internal: the marked mesh was not written");
  if (e.save_params) {
    if (e.req.robust && !e.req.robust_framed) e.params.robust_bits = static_cast<int>(e.req.robust->size());
    write_file_atomically(*e.save_params, saved_params_json(e.params, e.req.fragile ? &r.fragile_steps : nullptr).dump(2) + "\n");
  }
  print(e.as_json ? embed_command_json(e, a, r, output).dump(2) + "\n" : embed_command_text(e, a, r, output));
  return 0;
}

}  // namespace hwm::cli
