#include "batch/eval_report.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "cli/json_values.h"
#include "core/error.h"
#include "engine/image.h"
#include "io/atomic_file.h"

namespace hwm::app {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string fmt(double x, const char* f = "%.3f") {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

void line(engine::Image& img, double x0, double y0, double x1, double y1, const std::uint8_t c[4]) {
  const int n = static_cast<int>(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    const int x = static_cast<int>(std::lround(x0 + (x1 - x0) * t)), y = static_cast<int>(std::lround(y0 + (y1 - y0) * t));
    img.fill_rect(x, y, x + 2, y + 2, c);
  }
}

}  // namespace

// P_fn against P_fp on log-log axes (as Fig. 11), one curve per attack. The axes reach from 1 down to two
// decades below the smallest EER (at least 1e-8, as the paper's figure, at most 1e-30), so that every curve,
// which crosses the diagonal at its EER, is drawn; the legend's column is as wide as its longest entry.
engine::Image roc_plot(const std::vector<RocCurve>& curves) {
  double smallest = 1e-8;
  for (const RocCurve& c : curves)
    if (c.eer > 0) smallest = std::min(smallest, c.eer / 100);
  const int lo = std::max(-30, static_cast<int>(std::floor(std::log10(smallest))));  // the lowest decade
  const int step = (-lo + 9) / 10;                                                 // at most ~10 labels
  std::vector<std::string> legend;
  int legend_w = 0;
  for (const RocCurve& c : curves) {
    legend.push_back(c.attack + "  EER " + fmt(c.eer, "%.1e"));
    legend_w = std::max(legend_w, engine::text_width(legend.back(), 2));
  }
  const int L = 90, T = 60, B = 70, plot = 560, R = legend_w + 60;
  const int W = L + plot + R, H = T + plot + B;
  engine::Image img(W, H, 0xffffffffu);
  const std::uint8_t ink[4] = {20, 20, 20, 255}, grid[4] = {220, 220, 220, 255};
  const double span = -lo;
  auto px = [&](double p) { return L + (std::log10(std::max(p, std::pow(10.0, lo))) - lo) / span * plot; };
  auto py = [&](double p) { return H - B - (std::log10(std::max(p, std::pow(10.0, lo))) - lo) / span * plot; };
  for (int e = lo; e <= 0; e += step) {
    line(img, px(std::pow(10, e)), T, px(std::pow(10, e)), H - B, grid);
    line(img, L, py(std::pow(10, e)), L + plot, py(std::pow(10, e)), grid);
    const std::string lab = "1e" + std::to_string(e);
    engine::draw_text(img, static_cast<int>(px(std::pow(10, e))) - engine::text_width(lab, 2) / 2, H - B + 10, lab, ink, 2);
    engine::draw_text(img, L - 12 - engine::text_width(lab, 2), static_cast<int>(py(std::pow(10, e))) - 7, lab, ink, 2);
  }
  line(img, L, H - B, L + plot, H - B, ink);
  line(img, L, T, L, H - B, ink);
  const std::string xl = "false positive probability";
  engine::draw_text(img, L + plot / 2 - engine::text_width(xl, 2) / 2, H - 30, xl, ink, 2);
  engine::draw_text(img, 10, T - 22, "false negative probability", ink, 2);
  engine::draw_text(img, 10, 8, "ROC (Fig. 11): Gaussian fits of the correlations, per attack", ink, 2);
  const std::uint8_t colors[][4] = {{31, 119, 180, 255}, {255, 127, 14, 255}, {44, 160, 44, 255}, {214, 39, 40, 255},
                                    {148, 103, 189, 255}, {140, 86, 75, 255}, {227, 119, 194, 255}, {127, 127, 127, 255}};
  const double floor_p = std::pow(10.0, lo);
  for (size_t c = 0; c < curves.size(); ++c) {
    const std::uint8_t* col = colors[c % 8];
    for (size_t i = 1; i < curves[c].points.size(); ++i) {
      const auto& a = curves[c].points[i - 1];
      const auto& b = curves[c].points[i];
      if (a[1] < floor_p && b[1] < floor_p) continue;
      if (a[2] < floor_p && b[2] < floor_p) continue;
      line(img, px(a[1]), py(a[2]), px(b[1]), py(b[2]), col);
    }
    const int ly = T + 10 + static_cast<int>(c) * 26;
    img.fill_rect(L + plot + 15, ly, L + plot + 35, ly + 14, col);
    engine::draw_text(img, L + plot + 42, ly, legend[c], ink, 2);
  }
  return img;
}

namespace {

json cmp_or_null(double x) { return std::isnan(x) ? json(nullptr) : json(x); }

}  // namespace

void eval_options_from_json(const json& j, EvalOptions& o, const std::string& where) {
  if (!j.is_object()) throw ParameterError(where + ": \"eval\" must be an object");
  for (const auto& [k, v] : j.items())
    if (k != "roc" && k != "roc_runs" && k != "benchmark" && k != "threads" && k != "informed")
      throw ParameterError(where + ": unknown eval option \"" + k + "\"");
  try {
    o.roc = j.value("roc", o.roc);
    o.roc_runs = cli::json_int(j, "roc_runs", o.roc_runs, 0, 1000000);
    o.threads = cli::json_int(j, "threads", o.threads, 0, 4096);
  } catch (const InvalidParameter& e) {
    throw e.within(where);
  }
  if (j.contains("benchmark")) o.grid = default_grid(j["benchmark"].get<bool>());
  if (!j.value("informed", true)) o.connectivity.clear();
  if (o.roc_runs < 2 && o.roc) throw ParameterError(where + ": roc_runs must be at least 2");
}

namespace {

// results.json's summary: the mesh, the embedding's figures, the robust mode and the parameters.
json summary_json(const EvalResult& r, const EvalOptions& o, const std::string& mesh_name) {
  json j;
  j["mesh"] = mesh_name;
  j["vertices"] = r.vertices;
  j["levels"] = r.levels;
  j["embed_ms"] = r.embed_ms;
  j["extract_ms"] = r.extract_ms;
  j["watermark"] = {{"mrms_1e3", r.mrms}, {"hd_1e3", r.hd}, {"msdm", r.msdm}, {"correlation", r.correlation},
                    {"hc_intact", r.hc_intact}, {"fragile_invalid_vertices", r.fragile_invalid}};
  j["robust_mode"] = robust_mode_name(o.params.robust);
  if (o.compare) {
    j["compare_mode"] = robust_mode_name(*o.compare);
    j["compare"] = {{"mrms_1e3", cmp_or_null(r.compare_mrms)}, {"msdm", cmp_or_null(r.compare_msdm)},
                    {"correlation", cmp_or_null(r.compare_correlation)}, {"hc_intact", r.compare_hc_intact},
                    {"hc_scheme", "paper"}};
  }
  j["hc_scheme"] = hc_scheme_name(o.params.hc.scheme);
  j["params"] = {{"epsilon_rob", o.params.robust.epsilon}, {"alpha_rob", o.params.robust.alpha},
                 {"G", o.params.hc.group}, {"epsilon_hc", o.params.hc.epsilon}, {"hc_step", o.params.hc.step},
                 {"M", o.params.fragile.symbols},
                 {"delta_theta", o.params.fragile.delta_theta}, {"delta_r", o.params.fragile.delta_r},
                 {"max_levels", o.params.max_levels}};
  return j;
}

// The grid's rows as results.csv and as results.json's "attacks".
std::string rows_csv(const EvalResult& r) {
  std::ostringstream csv;
  csv << "family,level,attack,runs,mrms_1e3,hd_1e3,msdm,correlation,ber,hc_intact,fragile_invalid_fraction,structure_lost,"
         "compare_hc_intact,paper_hc\n";
  for (const EvalRow& row : r.rows)
    csv << '"' << row.family << "\",\"" << row.label << "\",\"" << row.description << "\"," << row.runs << ','
        << fmt(row.mrms, "%.6g") << ',' << fmt(row.hd, "%.6g") << ',' << (row.msdm >= 0 ? fmt(row.msdm, "%.6g") : "") << ','
        << fmt(row.correlation, "%.6g") << ',' << fmt(row.ber, "%.6g") << ',' << row.hc_intact << ','
        << fmt(row.fragile_invalid, "%.6g") << ',' << (row.structure_lost ? 1 : 0) << ','
        << (std::isnan(row.compare_hc_intact) ? std::string() : fmt(row.compare_hc_intact, "%.6g")) << ',' << row.paper_hc
        << "\n";
  return csv.str();
}

json rows_json(const EvalResult& r) {
  json rows = json::array();
  for (const EvalRow& row : r.rows)
    rows.push_back({{"family", row.family}, {"level", row.label}, {"attack", row.description}, {"runs", row.runs},
                    {"mrms_1e3", row.mrms}, {"hd_1e3", row.hd}, {"msdm", row.msdm >= 0 ? json(row.msdm) : json(nullptr)},
                    {"correlation", row.correlation}, {"ber", row.ber}, {"hc_intact", row.hc_intact},
                    {"compare_correlation", cmp_or_null(row.compare_correlation)},
                    {"paper_correlation", cmp_or_null(row.paper_correlation)}, {"fragile_invalid_fraction", row.fragile_invalid},
                    {"compare_hc_intact", cmp_or_null(row.compare_hc_intact)},
                    {"paper_hc", row.paper_hc.empty() ? json(nullptr) : json(row.paper_hc)},
                    {"structure_lost", row.structure_lost}});
  return rows;
}

// results.md's opening: what the columns mean, Table III, the robust mode (and the compared one).
std::string watermark_markdown(const EvalResult& r, const EvalOptions& o, const std::string& mesh_name) {
  std::ostringstream md;
  md << "# Evaluation of " << mesh_name << "\n\n";
  md << "MRMS and HD in 1e-3 of the unit-sphere mesh (the input is normalised first, as in Section VII-A); Metro "
        "default sampling. Correlation: normalised correlation of the robust payload (Section VII-B), averaged over "
        "the seeds. Parameters: epsilon_rob " << o.params.robust.epsilon << ", alpha_rob " << o.params.robust.alpha
     << ", high-capacity " << hc_scheme_name(o.params.hc.scheme)
     << (o.params.hc.scheme == HighCapacityOptions::Scheme::kPaper
             ? " (G " + fmt(o.params.hc.group, "%g") + ", epsilon_hc " + fmt(o.params.hc.epsilon, "%g") + ")"
             : " (step " + fmt(o.params.hc.step, "%g") + ")")
     << ", M " << o.params.fragile.symbols << ".\n\n";
  md << "## Watermarking (Table III)\n\n| Model | V | J | MRMS | HD | MSDM | Correlation | HC intact | Fragile invalid | "
        "Embedding (ms) | Extraction (ms) |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  md << "| " << mesh_name << " | " << r.vertices << " | " << r.levels << " | " << fmt(r.mrms) << " | " << fmt(r.hd)
     << " | " << fmt(r.msdm, "%.3f") << " | " << fmt(r.correlation, "%.2f") << " | " << (r.hc_intact ? "yes" : "no") << " | " << r.fragile_invalid
     << " | " << fmt(r.embed_ms, "%.1f") << " | " << fmt(r.extract_ms, "%.1f") << " |\n";
  md << "\nRobust mode: **" << robust_mode_name(o.params.robust) << "**";
  if (o.compare)
    md << "; compared with **" << robust_mode_name(*o.compare) << "** and the paper's high-capacity permutation code "
       << "(its own embedding: MRMS " << fmt(r.compare_mrms) << ", MSDM " << fmt(r.compare_msdm, "%.3f")
       << ", correlation without attack " << fmt(r.compare_correlation, "%.2f") << ", HC intact "
       << (r.compare_hc_intact ? "yes" : "no") << ")";
  md << ". Paper: the Rabbit's correlation in Tables IV-VI where the level is the paper's; Paper HC: what Section "
        "VII-B says of its high-capacity mark (it \"can resist until about 0.002% to 0.004% random additive noise\").\n";
  return md.str();
}

// One table per attack family (Tables IV to VI for noise, smoothing and quantisation).
std::string attack_tables_markdown(const EvalResult& r, bool cmp) {
  std::ostringstream md;
  std::string family;
  for (const EvalRow& row : r.rows) {
    if (row.family != family) {
      family = row.family;
      const char* table = family == "noise" ? " (Table IV)" : family == "smoothing" ? " (Table V)"
                          : family == "quantization" ? " (Table VI)" : "";
      md << "\n## " << family << table << "\n\n| Attack | MRMS | HD | MSDM | Correlation |"
         << (cmp ? " Correlation (compared) |" : "") << " Paper (Rabbit) | BER | HC intact |"
         << (cmp ? " HC intact (paper's code) |" : "") << " Paper HC | Fragile invalid |\n"
         << "|---|---|---|---|---|" << (cmp ? "---|" : "") << "---|---|---|" << (cmp ? "---|" : "") << "---|---|\n";
    }
    md << "| " << row.label << (row.runs > 1 ? " (" + std::to_string(row.runs) + " seeds)" : "") << " | "
       << fmt(row.mrms) << " | " << fmt(row.hd) << " | " << (row.msdm >= 0 ? fmt(row.msdm) : std::string("-")) << " | "
       << fmt(row.correlation, "%.2f") << " | "
       << (cmp ? fmt(row.compare_correlation, "%.2f") + " | " : std::string())
       << (std::isnan(row.paper_correlation) ? std::string("-") : fmt(row.paper_correlation, "%.2f")) << " | "
       << fmt(row.ber, "%.3f")
       << " | " << fmt(row.hc_intact * 100, "%.0f") << "% | "
       << (cmp ? fmt(row.compare_hc_intact * 100, "%.0f") + "% | " : std::string())
       << (row.paper_hc.empty() ? std::string("-") : row.paper_hc) << " | " << fmt(row.fragile_invalid * 100, "%.1f")
       << "% |\n";
  }
  return md.str();
}

// The connectivity attacks read informed: results.md's table and results.json's "connectivity".
std::string connectivity_markdown(const EvalResult& r, bool cmp) {
  std::ostringstream md;
  md << "\n## Connectivity attacks, informed extraction (docs/informed.md)\n\nThe watermarked mesh is the reference; "
        "the blind columns read the attacked mesh alone, which these attacks leave without its semiregular structure.\n\n"
        "| Attack | V | Correlation (informed) | Intact | Erased edges | RMS residual | Time (ms) | Correlation (blind) |"
     << (cmp ? " Correlation (compared, blind) |" : "") << "\n|---|---|---|---|---|---|---|---|" << (cmp ? "---|" : "") << "\n";
  for (const ConnectivityRow& c : r.connectivity)
    md << "| " << c.label << " | " << c.vertices << " | " << fmt(c.informed_correlation, "%.2f") << " | "
       << (c.informed_intact ? "yes" : "no") << " | " << c.erased_edges << " of " << c.marked_edges << " | "
       << fmt(c.rms_residual, "%.2e") << " | " << fmt(c.ms, "%.0f") << " | "
       << (c.structure_lost ? std::string("lost") : fmt(c.blind_correlation, "%.2f")) << " |"
       << (cmp ? " " + (c.structure_lost ? std::string("lost") : fmt(c.compare_blind_correlation, "%.2f")) + " |" : std::string()) << "\n";
  return md.str();
}

json connectivity_json(const EvalResult& r) {
  json cj = json::array();
  for (const ConnectivityRow& c : r.connectivity)
    cj.push_back({{"attack", c.label}, {"description", c.description}, {"vertices", c.vertices},
                  {"informed_correlation", c.informed_correlation}, {"informed_intact", c.informed_intact},
                  {"erased_edges", c.erased_edges}, {"marked_edges", c.marked_edges},
                  {"rms_residual", c.rms_residual}, {"time_ms", c.ms}, {"structure_lost", c.structure_lost},
                  {"blind_correlation", c.structure_lost ? json(nullptr) : json(c.blind_correlation)},
                  {"compare_blind_correlation", cmp_or_null(c.compare_blind_correlation)}});
  return cj;
}

// The ROC: results.md's table, roc.csv, roc.png, and results.json's "roc".
std::string roc_markdown(const EvalResult& r, const EvalOptions& o) {
  std::ostringstream md;
  md << "\n## ROC (Section VII-C, Fig. 11)\n\n" << o.roc_runs
     << " random payloads and keys; right key and payload against a wrong key and payload; Gaussian fits.\n\n"
        "| Attack | mean right | sd right | mean wrong | sd wrong | EER | threshold |\n|---|---|---|---|---|---|---|\n";
  for (const RocCurve& c : r.roc)
    md << "| " << c.attack << " | " << fmt(c.mean_right) << " | " << fmt(c.sd_right) << " | " << fmt(c.mean_wrong)
       << " | " << fmt(c.sd_wrong) << " | " << fmt(c.eer, "%.2e") << " | " << fmt(c.eer_threshold) << " |\n";
  return md.str();
}

json write_roc(const EvalResult& r, const std::string& dir) {
  std::ostringstream roc;
  roc << "attack,threshold,p_fp,p_fn\n";
  json rj = json::array();
  for (const RocCurve& c : r.roc) {
    for (const auto& p : c.points) roc << '"' << c.attack << "\"," << fmt(p[0], "%.4f") << ',' << fmt(p[1], "%.6e") << ',' << fmt(p[2], "%.6e") << "\n";
    rj.push_back({{"attack", c.attack}, {"mean_right", c.mean_right}, {"sd_right", c.sd_right},
                  {"mean_wrong", c.mean_wrong}, {"sd_wrong", c.sd_wrong}, {"eer", c.eer},
                  {"eer_threshold", c.eer_threshold}, {"right", c.right}, {"wrong", c.wrong}});
  }
  write_file_atomically(dir + "/roc.csv", roc.str());
  engine::write_png(roc_plot(r.roc), dir + "/roc.png");
  return rj;
}

}  // namespace

json write_eval_report(const EvalResult& r, const EvalOptions& o, const std::string& mesh_name, const std::string& dir) {
  fs::create_directories(dir);
  json j = summary_json(r, o, mesh_name);
  j["attacks"] = rows_json(r);
  write_file_atomically(dir + "/results.csv", rows_csv(r));
  const bool cmp = o.compare.has_value();
  std::string md = watermark_markdown(r, o, mesh_name) + attack_tables_markdown(r, cmp);
  if (!r.connectivity.empty()) {
    md += connectivity_markdown(r, cmp);
    j["connectivity"] = connectivity_json(r);
  }
  if (!r.roc.empty()) {
    md += roc_markdown(r, o);
    j["roc"] = write_roc(r, dir);
  }
  write_file_atomically(dir + "/results.md", md);
  write_file_atomically(dir + "/results.json", j.dump(2) + "\n");
  return j;
}

}  // namespace hwm::app
