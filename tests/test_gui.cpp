// The viewer under Xvfb, driven by a scripted action list (tests/gui/embed_heatmap.json): it embeds,
// shows the heatmap, runs a long attack while frames keep coming, shows the authentication map, cancels
// a job. The screenshots must show the mesh with heatmap colours and the red tampered region.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include "engine/image.h"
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
nlohmann::json run_script(const std::string& dir, const std::string& script) {
  std::ofstream(dir + "/script.json") << script;
  const std::string report = dir + "/report.json";
  const std::string cmd = "cd " + dir + " && xvfb-run -a -s '-screen 0 1600x1000x24' " + HWM_BINARY_DIR +
                          "/app/hwm --script script.json --script-report " + report + " > gui.log 2>&1";
  if (std::system(cmd.c_str()) != 0) return nullptr;
  std::ifstream f(report);
  return nlohmann::json::parse(f);
}

TEST(Gui, ScriptedEmbedHeatmapAttackAndCancelUnderXvfb) {
  const std::string dir = test::temp_dir("gui");
  const std::string report = dir + "/report.json";
  const std::string cmd = "cd " + dir + " && xvfb-run -a -s '-screen 0 1600x1000x24' " + HWM_BINARY_DIR +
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
  const std::string mesh = test::shared("semiregular/wtt_dragon_500_2000_8000_32000.off");
  const std::string script = R"([
    {"action": "msdm", "on": false},
    {"action": "open", "file": ")" + mesh + R"("},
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
  // The copied extract command, run as a user would paste it, reads the GUI's payload.
  const std::string extract = r["copied_commands"]["extract"].get<std::string>();
  ASSERT_EQ(extract.rfind("hwm extract ", 0), 0u) << extract;
  EXPECT_NE(extract.find("--G 12"), std::string::npos) << extract;
  EXPECT_NE(extract.find("--max-levels"), std::string::npos) << extract;  // the J the viewer chose
  const std::string cmd = std::string(HWM_BINARY_DIR) + "/app/" + extract + " --json > " + dir + "/x.json";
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
