// The viewer under Xvfb, driven by a scripted action list (tests/gui/embed_heatmap.json): it embeds,
// shows the heatmap, runs a long attack while frames keep coming (and cancels it), shows the authentication
// map, cancels another job. The screenshots must show the mesh with heatmap colours and the red tampered region.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include "core/error.h"
#include "engine/image.h"
#include "io/atomic_file.h"
#include "viewer/prefs.h"
#include "viewer/text_wrap.h"
#include "test_meshes.h"

namespace hwm {
namespace {

struct Counts {
  int viridis = 0, red = 0, light = 0;
};

Counts count(const engine::Image& img, int x0) {
  Counts c;
  for (int y = 0; y < img.height; ++y)
    for (int x = x0; x < img.width; ++x) {
      const std::uint8_t* p = img.at(x, y);
      const int r = p[0], g = p[1], b = p[2];
      if (b > r + 30 && g > 20 && r < 90) ++c.viridis;             // the dark blue-green half of viridis
      if (r > 150 && g < 70 && b < 70) ++c.red;
      if (r > 180 && g > 180 && b > 180) ++c.light;
    }
  return c;
}

// Writes `script` to DIR/script.json, runs the viewer on it under Xvfb and returns its report (null when the
// viewer failed; its output is in DIR/gui.log).
// Each test has its own configuration folder (the remembered window size, the recent files).
nlohmann::json run_script(const std::string& dir, const std::string& script, const std::string& options = "") {
  std::ofstream(dir + "/script.json") << script;
  const std::string report = dir + "/report.json";
  const std::string cmd = "cd " + dir + " && XDG_CONFIG_HOME=" + dir + "/config xvfb-run -a -s '-screen 0 1600x1000x24' " + HWM_BINARY_DIR +
                          "/app/hwm " + options + " --script script.json --script-report " + report + " > gui.log 2>&1";
  if (std::system(cmd.c_str()) != 0) return nullptr;
  std::ifstream f(report);
  return nlohmann::json::parse(f);
}

TEST(Gui, ScriptedEmbedHeatmapAttackAndCancelUnderXvfb) {
  const std::string dir = test::temp_dir("gui");
  const std::string report = dir + "/report.json";
  const std::string cmd = "cd " + dir + " && XDG_CONFIG_HOME=" + dir + "/config xvfb-run -a -s '-screen 0 1600x1000x24' " + HWM_BINARY_DIR +
                          "/app/hwm --script " + HWM_SOURCE_DIR + "/tests/gui/embed_heatmap.json --script-report " + report +
                          " > gui.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "see " << dir << "/gui.log";
  std::ifstream f(report);
  const nlohmann::json r = nlohmann::json::parse(f);
  EXPECT_FALSE(r["failed"].get<bool>()) << r.dump(2);
  // The frame loop kept running while the long smoothing job ran.
  EXPECT_GE(r["frames_while_busy"].get<int>(), 5);
  bool cancelled = false;
  for (const auto& e : r["events"]) cancelled |= e.get<std::string>().find("cancelled") != std::string::npos;
  EXPECT_TRUE(cancelled);
  EXPECT_EQ(r["checks"]["watermarked"]["robust"]["ber"].get<double>(), 0.0);

  const Counts heat = count(engine::read_png(dir + "/heatmap_window.png"), 450);
  EXPECT_GT(heat.viridis, 20000) << "the heatmap colours fill the mesh";
  const Counts auth = count(engine::read_png(dir + "/authentication_window.png"), 450);
  EXPECT_GT(auth.light, 20000) << "the valid part is white";
  EXPECT_GT(auth.red, 150) << "the tampered ear is red";
  // MSDM / MSDM2 (on by default) after embedding and after the local attack, and the local MSDM map.
  const auto& dw = r["distortion"]["watermarked"];
  EXPECT_GT(dw["mrms"].get<double>(), 0);
  EXPECT_GT(dw["msdm"].get<double>(), 0);
  EXPECT_LT(dw["msdm"].get<double>(), 1);
  EXPECT_GT(dw["msdm2"].get<double>(), 0);
  EXPECT_LT(dw["msdm2"].get<double>(), 1);
  EXPECT_GT(r["distortion"]["attacked"]["msdm"].get<double>(), 0);
  const Counts msdm_map = count(engine::read_png(dir + "/msdm_window.png"), 450);
  EXPECT_GT(msdm_map.viridis, 20000) << "the local MSDM colours fill the mesh";
  // After the cancel the attacked mesh shown is still the locally attacked one.
  const Counts after = count(engine::read_png(dir + "/after_cancel_window.png"), 450);
  EXPECT_GT(after.red, 150);
}

TEST(Gui, AnIrregularMeshIsOfferedTheRemeshPanelAndThenCarriesTheMarks) {
  const std::string dir = test::temp_dir("gui_remesh");
  std::string script = nlohmann::json::parse(std::ifstream(std::string(HWM_SOURCE_DIR) + "/tests/gui/remesh_irregular.json")).dump();
  const std::string asset = std::string(HWM_SOURCE_DIR) + "/assets/bunny_irregular.obj";
  script.replace(script.find("ASSET"), 5, asset);
  const nlohmann::json r = run_script(dir, script);
  ASSERT_TRUE(r.is_object()) << "see " << dir << "/gui.log";
  EXPECT_FALSE(r["failed"].get<bool>()) << r.dump(2);
  bool said_not_semiregular = false, remeshed = false;
  for (const auto& e : r["events"]) {
    said_not_semiregular |= e.get<std::string>().find("not semiregular") != std::string::npos;
    remeshed |= e.get<std::string>().find("remeshed:") != std::string::npos;
  }
  EXPECT_TRUE(said_not_semiregular) << r.dump(2);
  EXPECT_TRUE(remeshed) << r.dump(2);
  EXPECT_TRUE(r["loaded"]["semiregular"].get<bool>());
  EXPECT_EQ(r["loaded"]["levels"].get<int>(), 3);
  EXPECT_EQ(r["checks"]["watermarked"]["robust"]["ber"].get<double>(), 0.0);
  EXPECT_TRUE(r["checks"]["watermarked"]["high_capacity"]["intact"].get<bool>());
  // The second remesh, with the auto base size, started again from the irregular input (not from the first
  // remesh's output) and its report is the viewer's: levels 0 .. 3, the targets, the sizes tried from 100.
  int remeshes = 0;
  for (const auto& e : r["events"]) remeshes += e.get<std::string>().find("remeshed:") != std::string::npos;
  EXPECT_EQ(remeshes, 2) << r.dump(2);
  const nlohmann::json& q = r["remesh"];
  ASSERT_TRUE(q.is_object()) << r.dump(2);
  EXPECT_EQ(q["level_quality"].size(), 4u);
  ASSERT_GE(q["tried"].size(), 1u);
  EXPECT_EQ(q["tried"][0]["base_vertices"].get<int>(), 100);
  EXPECT_EQ(q["targets_met"].get<bool>(), q["tried"].back()["met"].get<bool>());
  EXPECT_EQ(q["targets"]["min_angle_deg"].get<double>(), 1.0);
  if (q["targets_met"].get<bool>())
    for (const auto& l : q["level_quality"]) EXPECT_GE(l["min_angle_deg"].get<double>(), 1.0);
}

}  // namespace
}  // namespace hwm

namespace hwm {
namespace {

// Issue 25 through the viewer: a tolerance set in the parameters, embed, the watermarked mesh verifies whole.
TEST(Gui, FragileToleranceVerifiesTheUntouchedOutput) {
  const std::string dir = test::temp_dir("gui_fragile");
  std::ifstream in(std::string(HWM_SOURCE_DIR) + "/tests/gui/fragile_tolerance.json");
  std::string script((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const Mesh m = read_mesh(test::shared("semiregular/wtt_dragon_500_2000_8000_32000.off"));
  Vec3 lo = m.points[0], hi = m.points[0];
  for (const Vec3& p : m.points) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  char tol[32];
  std::snprintf(tol, sizeof tol, "%.17g", 1e-5 * norm(hi - lo));
  script.replace(script.find("\"MESH\""), 6, "\"" + test::shared("semiregular/wtt_dragon_500_2000_8000_32000.off") + "\"");
  script.replace(script.find("\"TOL\""), 5, tol);
  const nlohmann::json r = run_script(dir, script);
  ASSERT_TRUE(r.is_object()) << "see " << dir << "/gui.log";
  EXPECT_FALSE(r["failed"].get<bool>()) << r.dump(2);
  const auto& frag = r["checks"]["watermarked"]["fragile"];
  EXPECT_EQ(frag["invalid_vertices"].get<int>(), 0) << frag.dump(2);
  EXPECT_GT(frag["steps"]["rho"].get<double>(), 0);
  EXPECT_EQ(frag["storage"].get<std::string>(), "tolerance");
}

}  // namespace
}  // namespace hwm

namespace hwm {
namespace {

// Issue 18 through the viewer: embed, decimate, read the decimated mesh against the watermarked one in memory;
// the reference and the aligned suspect are shown side by side with the distance map.
TEST(Gui, ExtractWithReferenceReadsADecimatedMesh) {
  const std::string dir = test::temp_dir("gui_informed");
  // The bundled 16k bunny (the 32k dragon took 80 s under the sanitizers; the informed tests cover it).
  const std::string script = R"([
    {"action": "msdm", "on": false},
    {"action": "embed"},
    {"action": "attack", "attack": {"simplify": 0.5, "similarity": true, "reorder": true}},
    {"action": "extract_reference", "version": "attacked"},
    {"action": "frames", "count": 3},
    {"action": "screenshot", "file": "informed.png"},
    {"action": "quit"}
  ])";
  const nlohmann::json r = run_script(dir, script);
  ASSERT_TRUE(r.is_object()) << "see " << dir << "/gui.log";
  EXPECT_FALSE(r["failed"].get<bool>()) << r.dump(2);
  ASSERT_TRUE(r.contains("informed")) << r.dump(2);
  EXPECT_TRUE(r["informed"]["registration"]["matched"].get<bool>());
  EXPECT_TRUE(r["informed"]["robust"]["intact"].get<bool>()) << r["informed"].dump(2);
  EXPECT_EQ(r["informed"]["robust"]["correlation"].get<double>(), 1.0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/informed.png"));
}

}  // namespace
}  // namespace hwm

namespace hwm {
namespace {

// Issue 22's bugs 2, 3, 7 and 9 through the viewer: a second mesh is drawn (it used to keep the first one's
// buffers), the local attack's centre does not carry over to it, "fixed" range starts from the range shown,
// and Save does not replace an existing file unless told to.
TEST(Gui, SecondMeshIsShownAndItsStateStartsClean) {
  const std::string dir = test::temp_dir("gui_second_mesh");
  const std::string a = test::shared("semiregular/ssp_bunny_random_subdiv_s3.obj");
  const std::string b = test::shared("semiregular/neuralsubdiv_cartoon_elephant_001_subd2.obj");
  std::ofstream(dir + "/kept.off") << "precious\n";
  const nlohmann::json script = nlohmann::json::array({
      {{"action", "open"}, {"file", a}},
      {{"action", "attack"}, {"attack", {{"local-noise", 0.002}, {"center", 3000}, {"radius", 0.1}, {"seed", 1}}}},
      {{"action", "embed"}},
      {{"action", "view"}, {"left", "watermarked"}, {"map", "total"}},
      {{"action", "frames"}, {"count", 3}},
      {{"action", "view"}, {"range", "fixed"}},
      {{"action", "frames"}, {"count", 2}},
      {{"action", "save"}, {"version", "watermarked"}, {"file", dir + "/kept.off"}},
      {{"action", "save"}, {"version", "watermarked"}, {"file", dir + "/replaced.off"}},
      {{"action", "save"}, {"version", "original"}, {"file", dir + "/replaced.off"}, {"overwrite", true}},
      {{"action", "open"}, {"file", b}},
      {{"action", "frames"}, {"count", 3}},
      {{"action", "quit"}}});
  const nlohmann::json r = run_script(dir, script.dump(1));
  ASSERT_TRUE(r.is_object()) << "see " << dir << "/gui.log";
  const int vb = read_mesh(b).num_vertices();
  EXPECT_EQ(r["shown"]["left_version"].get<std::string>(), "original");
  EXPECT_EQ(r["shown"]["left_uploaded_vertices"].get<int>(), vb);  // bug 2: B is what is drawn
  EXPECT_EQ(r["loaded"]["vertices"].get<int>(), vb);
  EXPECT_EQ(r["attack_region"]["center"].get<int>(), -1);  // bug 3: A's vertex 3000 means nothing on B
  // Bug 7: "fixed" took the range shown, not 0..1.
  const auto& range = r["range"];
  EXPECT_EQ(range["lo"].get<double>(), range["used"][0].get<double>());
  EXPECT_EQ(range["hi"].get<double>(), range["used"][1].get<double>());
  EXPECT_FALSE(range["lo"].get<double>() == 0 && range["hi"].get<double>() == 1) << range.dump();
  // Bug 9: the existing file is kept and the script says why; with "overwrite" the file is replaced.
  std::ifstream kept(dir + "/kept.off");
  std::string first;
  std::getline(kept, first);
  EXPECT_EQ(first, "precious");
  std::string events;
  for (const auto& e : r["events"]) events += e.get<std::string>() + "\n";
  EXPECT_NE(events.find(dir + "/kept.off exists"), std::string::npos) << events;
  EXPECT_EQ(read_mesh(dir + "/replaced.off").num_vertices(), read_mesh(a).num_vertices());
  EXPECT_NE(events.find("error: " + dir + "/kept.off exists"), std::string::npos) << events;  // in the log, in red
}

}  // namespace
}  // namespace hwm

namespace hwm {
namespace {

// Issue 22's workflow: the GUI and the CLI share one parameters file (Save, Reset, Load round-trip), and the
// copied CLI command, run, extracts the GUI's payload.
TEST(Gui, ParamsRoundTripAndTheCopiedCommandExtractsTheGuiPayload) {
  const std::string dir = test::temp_dir("gui_params");
  const std::string mesh = test::shared("semiregular/ssp_bunny_random_subdiv_s3.obj");
  const nlohmann::json script = nlohmann::json::array({
      {{"action", "open"}, {"file", mesh}},
      {{"action", "params"}, {"params", {{"G", 12}, {"epsilon_rob", 15.5}, {"M", 16}, {"sync", "length"}}}},
      {{"action", "save_params"}, {"file", dir + "/p.json"}},
      {{"action", "reset_params"}},
      {{"action", "save_params"}, {"file", dir + "/reset.json"}},
      {{"action", "load_params"}, {"file", dir + "/p.json"}},
      {{"action", "embed"}},
      {{"action", "frames"}, {"count", 2}},
      {{"action", "save"}, {"version", "watermarked"}, {"file", dir + "/w.off"}},
      {{"action", "copy_command"}},
      {{"action", "view"}, {"left", "watermarked"}},
      {{"action", "key"}, {"key", "space"}},  // shortcuts (docs/viewer.md): back to the original
      {{"action", "key"}, {"key", "5"}},      // the authentication map
      {{"action", "key"}, {"key", "w"}},
      {{"action", "key"}, {"key", "f1"}},
      {{"action", "frames"}, {"count", 2}},
      {{"action", "quit"}}});
  const nlohmann::json r = run_script(dir, script.dump(1));
  ASSERT_TRUE(r.is_object()) << "see " << dir << "/gui.log";
  EXPECT_FALSE(r["failed"].get<bool>()) << r["events"].dump(1);
  std::ifstream pf(dir + "/p.json"), rf(dir + "/reset.json");
  const nlohmann::json saved = nlohmann::json::parse(pf), reset = nlohmann::json::parse(rf);
  EXPECT_EQ(saved["G"].get<int>(), 12);
  EXPECT_EQ(saved["epsilon_rob"].get<double>(), 15.5);
  EXPECT_EQ(saved["sync"].get<std::string>(), "length");
  EXPECT_FALSE(saved.contains("key"));  // no secret in it
  EXPECT_EQ(reset["G"].get<int>(), 40);  // Reset: the defaults
  EXPECT_EQ(reset["sync"].get<std::string>(), "topology");
  EXPECT_EQ(r["params"]["G"].get<int>(), 12);  // Load: the saved ones again
  EXPECT_EQ(r["params"]["M"].get<int>(), 16);
  // The copied commands, run as a user would paste them: this executable by its path, a new output beside
  // the file the GUI saved (never over it), byte for byte the GUI's file, and the extraction reads the payload.
  const std::string embed_cmd = r["copied_commands"]["embed"].get<std::string>();
  const std::string extract = r["copied_commands"]["extract"].get<std::string>();
  const std::string exe = "'" + std::string(HWM_BINARY_DIR) + "/app/hwm' ";
  ASSERT_EQ(extract.rfind(exe + "extract ", 0), 0u) << extract;
  ASSERT_EQ(embed_cmd.rfind(exe + "embed ", 0), 0u) << embed_cmd;
  EXPECT_NE(embed_cmd.find("'" + dir + "/w_cli.off'"), std::string::npos) << embed_cmd;
  EXPECT_NE(extract.find("--G 12"), std::string::npos) << extract;
  EXPECT_NE(extract.find("--max-levels"), std::string::npos) << extract;  // the J the viewer chose
  ASSERT_EQ(std::system((embed_cmd + " > /dev/null").c_str()), 0) << embed_cmd;
  EXPECT_EQ(read_file(dir + "/w_cli.off"), read_file(dir + "/w.off"));
  const std::string cmd = extract + " --json > " + dir + "/x.json";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream xf(dir + "/x.json");
  const nlohmann::json x = nlohmann::json::parse(xf);
  EXPECT_EQ(x["robust"]["bits"].get<std::string>(), "c0ffee0123456789");
  EXPECT_TRUE(x["robust"]["intact"].get<bool>());
  EXPECT_EQ(x["high_capacity"]["text"].get<std::string>(), "hwm: hierarchical watermarking of semiregular meshes");
  EXPECT_EQ(x["fragile"]["invalid_vertices"].get<int>(), 0);
  // And the embed command names the same parameters.
  const std::string embed = r["copied_commands"]["embed"].get<std::string>();
  EXPECT_NE(embed.find("--epsilon-rob 15.5"), std::string::npos) << embed;
  EXPECT_NE(embed.find("--sync length"), std::string::npos) << embed;
  EXPECT_EQ(r["shown"]["left_version"].get<std::string>(), "original");
  EXPECT_EQ(r["view"]["map"].get<std::string>(), "authentication");
  EXPECT_TRUE(r["view"]["wireframe"].get<bool>());
  EXPECT_TRUE(r["view"]["help_open"].get<bool>());
}

}  // namespace
}  // namespace hwm

namespace hwm {
namespace {

// The bounding box of the mesh's pixels (white or red on the authentication map) below the labels, as
// fractions of the region [x0, x0 + w) x [0, h) of `img`: {left, top, right, bottom}.
std::array<double, 4> mesh_box(const engine::Image& img, int x0, int w, int skip_top) {
  int lo_x = w, lo_y = img.height, hi_x = -1, hi_y = -1;
  for (int y = skip_top; y < img.height; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* p = img.at(x0 + x, y);
      const bool light = p[0] > 150 && p[1] > 150 && p[2] > 150 && std::abs(p[0] - p[2]) < 40;
      const bool red = p[0] > 150 && p[1] < 70 && p[2] < 70;
      if (!light && !red) continue;
      lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x), lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
    }
  return {double(lo_x) / w, double(lo_y) / img.height, double(hi_x + 1) / w, double(hi_y + 1) / img.height};
}

// Pixels from column x0 on (the 3D area: the panel's frame time differs from run to run) whose colour differs
// by more than `tol` in some channel.
int differing_pixels(const engine::Image& a, const engine::Image& b, int x0, int tol) {
  int n = 0;
  for (int y = 0; y < std::min(a.height, b.height); ++y)
    for (int x = x0; x < std::min(a.width, b.width); ++x)
      for (int c = 0; c < 3; ++c)
        if (std::abs(a.at(x, y)[c] - b.at(x, y)[c]) > tol) {
          ++n;
          break;
        }
  return n;
}

bool overlaps(const nlohmann::json& a, const nlohmann::json& b) {
  const int ax = a[0], ay = a[1], aw = a[2], ah = a[3], bx = b[0], by = b[1], bw = b[2], bh = b[3];
  return ax < bx + bw && bx < ax + aw && ay < by + bh && by < ay + ah;
}

// Issue 22, bugs 5, 6 and 8 and the picking readout, at 1024 x 700 side by side: the colour bars have their
// own strips (they used to cover the mesh), the screenshot is the 3D area as shown at twice its size with the
// same framing (it used to be one part at another aspect ratio), nothing in the panels reaches past their
// edge with a 512-bit payload typed and every panel open, and a picked vertex is reported with its level,
// its map values and why the fragile mark calls it invalid, and marked on the mesh.
TEST(Gui, ColourBarsPickingAndScreenshotsAsOnScreen) {
  const std::string dir = test::temp_dir("gui_layout");
  const std::string hex128(128, 'a');
  const nlohmann::json r = run_script(dir, R"([
    {"action": "msdm", "on": false},
    {"action": "embed"},
    {"action": "attack", "attack": {"local-pull": 0.03, "center": 3667, "radius": 0.15}},
    {"action": "view", "map": "authentication", "side_by_side": true, "left": "watermarked", "right": "attacked"},
    {"action": "frames", "count": 3},
    {"action": "pick", "x": 790, "y": 350},
    {"action": "pick", "vertex": 3667, "version": "attacked"},
    {"action": "payload", "robust": ")" + hex128 + R"("},
    {"action": "panels"},
    {"action": "frames", "count": 3},
    {"action": "screenshot", "file": "window.png"},
    {"action": "shot", "file": "shot.png", "scale": 2},
    {"action": "quit"}
  ])", "--size 1024x700");
  ASSERT_TRUE(r.is_object()) << "see " << dir << "/gui.log";
  EXPECT_FALSE(r["failed"].get<bool>()) << r.dump(2);
  EXPECT_EQ(r["window"]["width"], 1024);
  // Bug 5: both parts show their legend, each beside its mesh's viewport.
  ASSERT_EQ(r["layout"].size(), 2u);
  for (const auto& l : r["layout"]) {
    ASSERT_FALSE(l["colorbar"].is_null()) << l.dump();
    EXPECT_FALSE(overlaps(l["colorbar"], l["mesh"])) << l.dump();
  }
  EXPECT_EQ(r["layout"][1]["label"], "attacked: local pull 0.03");
  // Bug 8: nothing clipped.
  EXPECT_EQ(r["overflow_px"].get<double>(), 0.0);
  // The readout: the click found a vertex of the attacked mesh; vertex 3667 (the pulled centre) is invalid,
  // with the edges that fail, its level and its map values.
  bool clicked = false;
  for (const auto& e : r["events"]) clicked |= e.get<std::string>().rfind("picked vertex ", 0) == 0 &&
                                               e.get<std::string>().find("of the attacked mesh") != std::string::npos;
  EXPECT_TRUE(clicked) << r["events"].dump(2);
  const auto& p = r["picked"];
  ASSERT_TRUE(p.is_object()) << r.dump(2);
  EXPECT_EQ(p["vertex"], 3667);
  EXPECT_EQ(p["version"], "attacked");
  EXPECT_GE(p["level"].get<int>(), 0);
  EXPECT_EQ(p["values"]["authentication"].get<double>(), 1.0);
  EXPECT_GT(p["values"]["distance"].get<double>(), 0.01);
  EXPECT_FALSE(p["authentication"]["valid"].get<bool>());
  EXPECT_GT(p["authentication"]["failing_edges"].get<int>(), 0);
  EXPECT_NE(p["authentication"]["why"].get<std::string>().find("invalid"), std::string::npos);
  // The ring of the picked vertex is drawn on the right part.
  const engine::Image win = engine::read_png(dir + "/window.png");
  int ring = 0;
  for (int y = 0; y < win.height; ++y)
    for (int x = 727; x < win.width; ++x) {
      const std::uint8_t* q = win.at(x, y);
      ring += q[0] > 230 && q[1] > 200 && q[1] < 245 && q[2] < 90;
    }
  EXPECT_GT(ring, 20) << "the picked vertex is marked";
  // Bug 6: the shot is the whole 3D area at twice its size, with the framing of the screen in each part.
  const engine::Image shot = engine::read_png(dir + "/shot.png");
  const int area_x = r["layout"][0]["area"][0], part_w = r["layout"][0]["area"][2];
  EXPECT_EQ(shot.width, 2 * 2 * part_w);
  EXPECT_EQ(shot.height, 2 * 700);
  for (int part = 0; part < 2; ++part) {
    const auto on_screen = mesh_box(win, area_x + part * part_w, part_w, 40);
    const auto in_shot = mesh_box(shot, part * 2 * part_w, 2 * part_w, 80);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(on_screen[k], in_shot[k], 0.02) << "part " << part << " side " << k;
  }
}

// Issue 22, bug 4: with every panel open and scrolled to the bottom (where Apply attack is), a running job's
// progress bar and Cancel stay in sight (they sat at the top of the scrolling part).
TEST(Gui, ARunningJobStaysInSightWithThePanelsScrolled) {
  const std::string dir = test::temp_dir("gui_job_line");
  const nlohmann::json r = run_script(dir, R"([
    {"action": "msdm", "on": false},
    {"action": "panels"},
    {"action": "frames", "count": 2},
    {"action": "scroll"},
    {"action": "frames", "count": 2},
    {"action": "attack", "attack": {"smooth": 3000, "lambda": 0.1}},
    {"action": "expect_busy"},
    {"action": "frames", "count": 6},
    {"action": "cancel"},
    {"action": "quit"}
  ])", "--size 1024x700");
  ASSERT_TRUE(r.is_object()) << "see " << dir << "/gui.log";
  EXPECT_FALSE(r["failed"].get<bool>()) << r.dump(2);
  const auto& j = r["job_line"];
  EXPECT_GT(j["panel_scroll"].get<double>(), 300) << "the panels were scrolled down";
  EXPECT_GE(j["busy_frames"].get<int>(), 4);
  EXPECT_EQ(j["cancel_visible"], j["busy_frames"]);
}

// Issue 24: an idle frame shows the last picture of the mesh again instead of drawing it (a million-vertex
// mesh took 600 ms a frame under llvmpipe); turning the camera or changing the style draws it once more.
TEST(Gui, IdleFramesShowTheLastPictureAndEachChangeRedrawsIt) {
  const std::string dir = test::temp_dir("gui_cache");
  const nlohmann::json idle = run_script(dir, R"([
    {"action": "frames", "count": 12},
    {"action": "screenshot", "file": "idle.png"},
    {"action": "quit"}
  ])", "--size 1024x700");
  ASSERT_TRUE(idle.is_object()) << "see " << dir << "/gui.log";
  EXPECT_FALSE(idle["failed"].get<bool>()) << idle.dump(2);
  const long long idle_draws = idle["scene_draws"];
  EXPECT_GE(idle["frames"].get<int>(), 12);
  EXPECT_GE(idle_draws, 1);
  EXPECT_LE(idle_draws, 3) << "idle frames drew the mesh again";
  const engine::Image still = engine::read_png(dir + "/idle.png");
  const int area_x = idle["layout"][0]["area"][0], area_w = idle["layout"][0]["area"][2];
  const auto box = mesh_box(still, area_x, area_w, 40);
  EXPECT_GT(box[2] - box[0], 0.2) << "the cached picture shows the mesh";
  EXPECT_GT(box[3] - box[1], 0.2) << "the cached picture shows the mesh";

  const nlohmann::json changed = run_script(dir, R"([
    {"action": "frames", "count": 12},
    {"action": "screenshot", "file": "before.png"},
    {"action": "view", "yaw": 70},
    {"action": "frames", "count": 4},
    {"action": "screenshot", "file": "turned.png"},
    {"action": "view", "wireframe": true},
    {"action": "frames", "count": 4},
    {"action": "screenshot", "file": "wire.png"},
    {"action": "quit"}
  ])", "--size 1024x700");
  ASSERT_TRUE(changed.is_object()) << "see " << dir << "/gui.log";
  EXPECT_FALSE(changed["failed"].get<bool>()) << changed.dump(2);
  EXPECT_GE(changed["scene_draws"].get<long long>(), idle_draws + 2) << "a turn and a style change draw the mesh";
  EXPECT_LE(changed["scene_draws"].get<long long>(), idle_draws + 4);
  const engine::Image before = engine::read_png(dir + "/before.png"), turned = engine::read_png(dir + "/turned.png"),
                      wire = engine::read_png(dir + "/wire.png");
  ASSERT_EQ(before.width, still.width);
  EXPECT_EQ(differing_pixels(still, before, area_x, 0), 0) << "the same idle picture in both runs";
  EXPECT_GT(differing_pixels(before, turned, area_x, 8), 2000) << "the turned camera is shown";
  EXPECT_GT(differing_pixels(turned, wire, area_x, 8), 2000) << "the wireframe is shown";
}

// Issue 24: a large semiregular mesh (the bunny Loop-subdivided twice, 524k faces) is drawn at a coarser
// level while the camera moves, and in full once it stops.
TEST(Gui, ALargeMeshMovesAsItsCoarseProxyAndStopsInFull) {
  const std::string dir = test::temp_dir("gui_proxy");
  const std::string hwm = std::string(HWM_BINARY_DIR) + "/app/hwm";
  const std::string once = dir + "/once.off", twice = dir + "/twice.off";
  ASSERT_EQ(std::system((hwm + " attack " + HWM_SOURCE_DIR + "/assets/bunny_semiregular.off " + once +
                         " --subdivide loop > /dev/null && " + hwm + " attack " + once + " " + twice +
                         " --subdivide loop > /dev/null").c_str()), 0);
  const nlohmann::json r = run_script(dir, R"([
    {"action": "frames", "count": 4},
    {"action": "view", "yaw": 25, "moving_frames": 3},
    {"action": "frames", "count": 1},
    {"action": "screenshot", "file": "moving.png"},
    {"action": "frames", "count": 6},
    {"action": "screenshot", "file": "still.png"},
    {"action": "quit"}
  ])", "--size 1024x700 " + twice);
  ASSERT_TRUE(r.is_object()) << "see " << dir << "/gui.log";
  EXPECT_FALSE(r["failed"].get<bool>()) << r.dump(2);
  EXPECT_EQ(r["loaded"]["vertices"], 262146);
  EXPECT_GE(r["coarse_draws"].get<int>(), 1) << r.dump(2);
  EXPECT_GE(r["scene_draws"].get<int>(), r["coarse_draws"].get<int>() + 2) << "the full mesh before and after";
  const engine::Image moving = engine::read_png(dir + "/moving.png"), still = engine::read_png(dir + "/still.png");
  const int area_x = r["layout"][0]["area"][0], area_w = r["layout"][0]["area"][2];
  const auto a = mesh_box(moving, area_x, area_w, 40), b = mesh_box(still, area_x, area_w, 40);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(a[k], b[k], 0.02) << "the proxy shows the mesh where it is, side " << k;
  EXPECT_GT(differing_pixels(moving, still, area_x, 8), 50) << "the still frame is the full mesh, not the proxy";
}

// --size and --ui-scale, remembered for the next session (in the configuration folder); a malformed size is
// refused with exit 2; a view preset turns the camera (top: the world's +y towards the viewer).
TEST(Gui, WindowSizeAndUiScaleAreRememberedAndPresetsTurnTheCamera) {
  const std::string dir = test::temp_dir("gui_prefs");
  const nlohmann::json first = run_script(dir, R"([{"action": "quit"}])", "--size 1100x760 --ui-scale 1.5");
  ASSERT_TRUE(first.is_object()) << "see " << dir << "/gui.log";
  EXPECT_EQ(first["window"]["width"], 1100);
  const nlohmann::json second = run_script(dir, R"([{"action": "view", "preset": "top"}, {"action": "frames", "count": 2},
                                                    {"action": "quit"}])");
  ASSERT_TRUE(second.is_object()) << "see " << dir << "/gui.log";
  EXPECT_EQ(second["window"]["width"], 1100);
  EXPECT_EQ(second["window"]["height"], 760);
  EXPECT_EQ(second["ui_scale"].get<double>(), 1.5);
  EXPECT_EQ(second["panel_width"], 645);
  const auto q = second["view"]["camera"]["rotation"];  // w, x, y, z
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  // The rotated +y axis: its z component 2 (y z + w x) must be 1.
  EXPECT_NEAR(2 * (y * z + w * x), 1.0, 1e-4);
  const std::string cmd = "cd " + dir + " && XDG_CONFIG_HOME=" + dir + "/config " + HWM_BINARY_DIR +
                          "/app/hwm --size 1100 --script none.json > bad_size.log 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 2);
  std::ifstream f(dir + "/bad_size.log");
  const std::string log((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(log.find("--size must be WIDTHxHEIGHT"), std::string::npos) << log;
}

// The messages' wrapping breaks at spaces only: numbers and id lists stay whole (Dear ImGui's own wrap breaks
// after '.' and ','); a token wider than the line alone is cut by characters.
TEST(ViewerText, WrapsAtSpacesOnlyAndCutsOnlyWhatCannotFit) {
  auto width = [](std::string_view s) { return static_cast<float>(s.size()); };  // one unit per character
  const auto lines = app::wrap_words("HD 2.73e-3, MRMS 6.95e-4 (x1e-3 of the diagonal: 1.71 / 0.433)", 20, width);
  for (const std::string& l : lines) EXPECT_LE(l.size(), 20u) << l;
  std::string joined;
  for (const std::string& l : lines) joined += (joined.empty() ? "" : " ") + l;
  EXPECT_EQ(joined, "HD 2.73e-3, MRMS 6.95e-4 (x1e-3 of the diagonal: 1.71 / 0.433)");
  for (const std::string& l : lines) {
    EXPECT_NE(l.back(), '.') << "a number was split: " << l;
    EXPECT_NE(l.front(), ' ');
  }
  const auto cut = app::wrap_words("/a/very/long/path/without/spaces.off", 10, width);
  ASSERT_EQ(cut.size(), 4u);
  EXPECT_EQ(cut[0], "/a/very/lo");
  EXPECT_EQ(app::wrap_words("one\ntwo", 80, width).size(), 2u);
  const auto indented = app::wrap_words("  level 1: the odd point of edge 2641", 16, width);  // indent kept
  ASSERT_GE(indented.size(), 2u);
  for (const std::string& l : indented) EXPECT_EQ(l.rfind("  ", 0), 0u) << l;
  EXPECT_EQ(app::parse_window_size("1280x800", "--size"), std::make_pair(1280, 800));
  EXPECT_THROW(app::parse_window_size("1280", "--size"), InvalidParameter);
  EXPECT_THROW(app::parse_window_size("100x100", "--size"), InvalidParameter);
}

}  // namespace
}  // namespace hwm

namespace hwm {
namespace {

// A newcomer's session driven through the widgets (clicks, typing, keys fed to ImGui as the window system's
// events are; tests/gui/newcomer.json): open through the dialog, refused values typed (never in force, Embed
// off), embed, undo / redo, a local attack centred by shift+click and a global one, the history compared side
// by side with Home and F, save through the dialog, an error message with a number key pressed behind it, the
// saved file opened and read, a screenshot through the dialog (it crashed the viewer), a cancel while
// measuring after a 1e9 local noise, and Ctrl+Q.
TEST(Gui, ANewcomerSessionThroughTheWidgets) {
  const std::string dir = test::temp_dir("gui_newcomer");
  std::filesystem::copy_file(std::string(HWM_SOURCE_DIR) + "/assets/bunny_semiregular.off", dir + "/bunny.off");
  std::string script = read_file(std::string(HWM_SOURCE_DIR) + "/tests/gui/newcomer.json");
  for (size_t at; (at = script.find("DIR")) != std::string::npos;) script.replace(at, 3, dir);
  std::ofstream(dir + "/script.json") << script;
  // No "quit" action: the session ends with Ctrl+Q (a viewer that ignored it would run into the timeout).
  const std::string cmd = "cd " + dir + " && XDG_CONFIG_HOME=" + dir + "/config timeout 300 xvfb-run -a -s '-screen 0 1600x1000x24' " +
                          HWM_BINARY_DIR + "/app/hwm --size 1500x950 --script script.json --script-report report.json > gui.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "see " << dir << "/gui.log";
  const nlohmann::json r = nlohmann::json::parse(read_file(dir + "/report.json"));
  ASSERT_FALSE(r["failed"].get<bool>()) << r["events"].dump(1);
  EXPECT_TRUE(r["field_errors"].empty()) << r["field_errors"].dump();
  // The saved watermarked file, opened and read: the marks of the typed parameters, intact.
  const nlohmann::json& c = r["checks"]["original"];
  EXPECT_TRUE(c["robust"]["intact"].get<bool>()) << c.dump(1).substr(0, 800);
  EXPECT_TRUE(c["high_capacity"]["intact"].get<bool>());
  EXPECT_EQ(c["fragile"]["invalid_vertices"].get<int>(), 0);
  EXPECT_EQ(r["params"]["alpha_rob"].get<double>(), 0.6);
  EXPECT_EQ(r["params"]["epsilon_rob"].get<double>(), 20);
  // The screenshot through the dialog, at the default name and scale 2.
  const engine::Image shot = engine::read_png(dir + "/hwm_screenshot_1.png");
  EXPECT_EQ(shot.width, 2 * (1500 - 430));
  // The cancel while measuring came back within a second and changed nothing.
  ASSERT_EQ(r["cancels"].size(), 1u) << r["cancels"].dump();
  EXPECT_EQ(r["cancels"][0]["phase"].get<std::string>(), "measuring");
  EXPECT_TRUE(r["cancels"][0]["cancelled"].get<bool>());
  EXPECT_LT(r["cancels"][0]["ms"].get<double>(), 1000);
  // Side by side after Home and after F: both halves show the bunny at one scale, filling its viewport
  // (Home used to frame it 1 / aspect times too far, a small bunny in each half).
  for (const char* file : {"side_by_side_home.png", "side_by_side_f.png"}) {
    const engine::Image img = engine::read_png(dir + "/" + file);
    const int half = (1500 - 430) / 2;
    const auto left = mesh_box(img, 430, half, 30), right = mesh_box(img, 430 + half, half, 30);
    const double wl = left[2] - left[0], wr = right[2] - right[0];
    EXPECT_GT(wl, 0.35) << file;
    EXPECT_NEAR(wl, wr, 0.05) << file;
  }
  // Opening the saved file started its own history and undo steps.
  EXPECT_TRUE(r["history"].empty());
}

}  // namespace
}  // namespace hwm

namespace hwm {
namespace {

// Real X events (xdotool through the X server, GLFW and ImGui's backend, not the script's input): a click on
// the mesh picks a vertex, quick key taps choose the authentication map and the wireframe, and Ctrl+Q quits.
// Taps used to be lost when pressed and released between two frames (ImGui 1.86 reads keys once a frame),
// and xdotool lets Ctrl go before Q, as fast fingers do.
TEST(Gui, RealKeyTapsAndAClickReachTheViewer) {
  if (std::system("command -v xdotool > /dev/null") != 0) GTEST_SKIP() << "xdotool is not installed (scripts/packages.txt)";
  const std::string dir = test::temp_dir("gui_xdotool");
  std::ofstream(dir + "/script.json") << R"([{"action": "frames", "count": 3}, {"action": "embed"}, {"action": "frames", "count": 3}])";
  std::ofstream(dir + "/events.sh") << "set -u\n"
                                       "XDG_CONFIG_HOME=" + dir + "/config " + HWM_BINARY_DIR + "/app/hwm --size 1200x800 "
                                       "--script script.json --script-report report.json > gui.log 2>&1 &\n"
                                       "P=$!\n"
                                       "W=$(xdotool search --sync --onlyvisible --name '^hwm' | head -1)\n"
                                       "sleep 4\n"
                                       "xdotool windowfocus \"$W\"\n"
                                       "xdotool mousemove 800 400 click 1\n"
                                       "sleep 0.5\n"
                                       "xdotool key 5\n"
                                       "sleep 0.3\n"
                                       "xdotool key w\n"
                                       "sleep 0.3\n"
                                       "xdotool key ctrl+q\n"
                                       "for i in $(seq 1 100); do kill -0 $P 2>/dev/null || break; sleep 0.2; done\n"
                                       "if kill -0 $P 2>/dev/null; then kill $P; echo 'Ctrl+Q did not quit'; exit 1; fi\n"
                                       "wait $P\n";
  const std::string cmd = "cd " + dir + " && timeout 120 xvfb-run -a -s '-screen 0 1600x1000x24' bash events.sh > events.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "see " << dir << "/events.log";
  const nlohmann::json r = nlohmann::json::parse(read_file(dir + "/report.json"));
  EXPECT_EQ(r["view"]["map"].get<std::string>(), "authentication");
  EXPECT_TRUE(r["view"]["wireframe"].get<bool>());
  EXPECT_FALSE(r["picked"].is_null()) << "the click on the mesh picked nothing";
}

}  // namespace
}  // namespace hwm

namespace hwm {
namespace {

// Cancel through the job line's button in the attack's own step (100000 smoothing iterations) and in the
// extraction after it (a subdivided dragon), each back within a second with nothing changed; an attack field
// refused as typed keeps Apply off; a fixed range's min typed above its max is refused in its field; a robust
// payload that is not hexadecimal keeps Embed off as it is typed (it used to fail at Embed, in a popup).
TEST(Gui, CancelInEveryStepAndRefusedFieldsThroughTheWidgets) {
  const std::string dir = test::temp_dir("gui_cancel");
  std::string script = read_file(std::string(HWM_SOURCE_DIR) + "/tests/gui/cancel_and_refusals.json");
  script.replace(script.find("DRAGON"), 6, test::shared("semiregular/wtt_dragon_500_2000_8000_32000.off"));
  const nlohmann::json r = run_script(dir, script);
  ASSERT_TRUE(r.is_object()) << "see " << dir << "/gui.log";
  ASSERT_FALSE(r["failed"].get<bool>()) << r["events"].dump(1);
  ASSERT_EQ(r["cancels"].size(), 2u) << r["cancels"].dump();
  const char* steps[] = {"attacking", "extracting"};
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(r["cancels"][i]["phase"].get<std::string>(), steps[i]);
    EXPECT_TRUE(r["cancels"][i]["cancelled"].get<bool>());
    EXPECT_LT(r["cancels"][i]["ms"].get<double>(), 1000) << steps[i];
  }
  EXPECT_FALSE(r["checks"].contains("attacked"));  // nothing was committed
  EXPECT_TRUE(r["attack_field_errors"].empty()) << r["attack_field_errors"].dump();  // noise mended to 0
  ASSERT_TRUE(r["view_field_errors"].contains("min")) << r["view_field_errors"].dump();
  EXPECT_NE(r["view_field_errors"]["min"].get<std::string>().find("min must be below max"), std::string::npos);
  EXPECT_LT(r["range"]["lo"].get<double>(), r["range"]["hi"].get<double>());  // the range in force stays valid
}

}  // namespace
}  // namespace hwm
