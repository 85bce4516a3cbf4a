// The parameter table (schemes/parameters.h) and every route into it (issue 20): each parameter gets its
// out-of-range values (0, negative, NaN, huge, fractional, the wrong JSON type) through the command line, a
// params file, a batch job and a GUI script; each must give a named error, exit 2 where it is a process, and
// write nothing. Also: the ranges the table promises, docs/parameters.md equal to `hwm params --markdown`,
// and typing 0 into the viewer's G field (it used to kill the viewer). And the command table
// (cli/command_table.h): docs/cli.md's table and the README's command list are its output, and every command's
// usage error prints its synopsis.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <iterator>
#include <sys/wait.h>

#include "batch/batch.h"
#include "cli/args.h"
#include "cli/command_table.h"
#include "cli/params.h"
#include "viewer/script.h"
#include "schemes/parameters.h"
#include "test_meshes.h"

namespace hwm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Runs a shell command; its exit status, with stdout + stderr in `out`.
int run(const std::string& cmd, std::string* out) {
  const std::string log = fs::temp_directory_path() / ("hwm_param_run_" + std::to_string(::getpid()) + ".txt");
  const int rc = std::system((cmd + " > " + log + " 2>&1").c_str());
  *out = slurp(log);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string hwm() { return std::string(HWM_BINARY_DIR) + "/app/hwm"; }

struct Case {
  const ParamSpec* spec;
  json value;       // for JSON routes
  std::string text; // for the command line
};

// The values each parameter must refuse: 0, negative, NaN, huge, fractional, beyond each end of its range,
// and the wrong type, keeping those outside the parameter's range (0 means "all edges" for the edge cap).
std::vector<Case> refused_cases() {
  std::vector<Case> out;
  for (const ParamSpec& p : parameter_table()) {
    if (p.type == ParamSpec::Type::kChoice) {
      out.push_back({&p, json("nonsense"), "nonsense"});
      out.push_back({&p, json(3), ""});
      continue;
    }
    if (p.type == ParamSpec::Type::kBool) {
      out.push_back({&p, json("yes"), ""});
      out.push_back({&p, json(1), ""});
      continue;
    }
    std::vector<double> numbers = {0, -3, -1e308, 1e308, std::nan(""), p.lo - 1, p.hi * 2 + 1};
    if (p.type == ParamSpec::Type::kInt) numbers.push_back(p.lo + 0.5);
    for (double v : numbers)
      if (!check_parameter(p, v).empty()) {
        char t[64];
        std::snprintf(t, sizeof t, "%.17g", v);
        out.push_back({&p, std::isnan(v) ? json("nan") : json(v), t});
      }
    out.push_back({&p, json("abc"), "abc"});
    out.push_back({&p, json(true), ""});
  }
  return out;
}

TEST(ParameterTable, RangesAreThePromisedOnes) {
  const ParamSpec* g = find_parameter("G");
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(check_parameter(*g, 0), "G must be an integer from 2 to 100000, not 0");
  EXPECT_EQ(check_parameter(*g, 2), "");
  EXPECT_EQ(check_parameter(*g, 100000), "");
  EXPECT_NE(check_parameter(*g, 100001), "");
  EXPECT_NE(check_parameter(*g, 2.5), "");
  EXPECT_NE(check_parameter(*find_parameter("alpha_rob"), 0), "");
  EXPECT_EQ(check_parameter(*find_parameter("alpha_rob"), 1), "");
  EXPECT_NE(check_parameter(*find_parameter("alpha_rob"), std::nan("")), "");
  EXPECT_EQ(check_parameter(*find_parameter("robust_max_edges"), 0), "");  // 0: all edges
  EXPECT_NE(check_parameter(*find_parameter("robust_max_edges"), -1), "");
  EXPECT_EQ(check_parameter(*find_parameter("hc_level"), -1), "");         // -1: J - 1
  EXPECT_NE(check_parameter(*find_parameter("hc_level"), 1), "");
  EXPECT_NE(check_parameter(*find_parameter("precision"), -1), "");
  EXPECT_NE(check_parameter(*find_parameter("precision"), 18), "");
  EXPECT_NE(check_parameter(*find_parameter("unsmooth_lambda"), 0.5), "");
  EXPECT_NE(check_parameter(*find_parameter("unsmooth"), 61), "");
  EXPECT_NE(check_parameter(*find_parameter("fragile_tolerance"), -1), "");
  EXPECT_NE(check_parameter(*find_parameter("epsilon_rob"), INFINITY), "");
  // The defaults are accepted, and every key and option is unique.
  EXPECT_TRUE(parameter_problems(WatermarkParams{}).empty());
  std::set<std::string> keys, flags;
  for (const ParamSpec& p : parameter_table()) {
    EXPECT_TRUE(keys.insert(p.key).second) << p.key;
    if (!p.flag.empty()) EXPECT_TRUE(flags.insert(p.flag).second) << p.flag;
    EXPECT_FALSE(p.help.empty()) << p.key;
  }
  // The library's entry points check the set: a caller that bypasses the table gets the same error.
  WatermarkParams bad;
  bad.hc.group = 0;
  EXPECT_THROW(validate_parameters(bad), InvalidParameter);
}

TEST(ParameterTable, DocsTableIsTheGeneratedOne) {
  std::string out;
  ASSERT_EQ(run(hwm() + " params --markdown", &out), 0) << out;
  const std::string doc = slurp(std::string(HWM_SOURCE_DIR) + "/docs/parameters.md");
  const std::string begin = "<!-- generated by `hwm params --markdown`: do not edit by hand -->\n";
  const size_t a = doc.find(begin), b = doc.find("<!-- end of the generated table -->");
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  EXPECT_EQ(doc.substr(a + begin.size(), b - a - begin.size()), out)
      << "docs/parameters.md is out of date: paste `hwm params --markdown` between its markers";
}

// The text between `begin` and `end` in a document of the tree.
std::string generated_block(const std::string& doc_path, const std::string& begin, const std::string& end) {
  const std::string doc = slurp(std::string(HWM_SOURCE_DIR) + "/" + doc_path);
  const size_t a = doc.find(begin), b = doc.find(end);
  if (a == std::string::npos || b == std::string::npos || b < a) return "(markers missing in " + doc_path + ")";
  return doc.substr(a + begin.size(), b - a - begin.size());
}

TEST(CommandTable, CliDocAndReadmeAreGenerated) {
  std::string out;
  ASSERT_EQ(run(hwm() + " help --markdown", &out), 0) << out;
  EXPECT_EQ(out, cli::commands_markdown());
  EXPECT_EQ(generated_block("docs/cli.md", "<!-- generated by `hwm help --markdown`: do not edit by hand -->\n",
                            "<!-- end of the generated commands -->"),
            out)
      << "docs/cli.md is out of date: paste `hwm help --markdown` between its markers";
  ASSERT_EQ(run(hwm() + " help --readme", &out), 0) << out;
  EXPECT_EQ(generated_block("README.md", "<!-- generated by `hwm help --readme`: do not edit by hand -->\n```\n",
                            "```\n<!-- end of the generated commands -->"),
            out)
      << "README.md is out of date: paste `hwm help --readme` between its markers";
}

TEST(CommandTable, EveryUsageErrorAndHelpComesFromTheTable) {
  std::set<std::string> names;
  for (const cli::CommandForm& f : cli::command_table()) {
    EXPECT_FALSE(f.summary.empty() || f.description.empty() || f.docs.empty()) << f.name;
    const std::string first = f.usage.substr(0, f.usage.find('\n'));
    EXPECT_EQ(first.rfind("hwm", 0), 0u) << first;
    if (f.name.empty()) continue;
    names.insert(f.name);
    std::string out;
    // A command given a positional too many (or none) names its synopsis and exits 2.
    const std::string wrong = f.name == "--batch" ? " a.json b.json" : f.name == "help" ? " embed extract" : " a b c";
    EXPECT_EQ(run(hwm() + " " + f.name + wrong, &out), 2) << f.name << ": " << out;
    EXPECT_NE(out.find("usage: "), std::string::npos) << f.name << ": " << out;
    EXPECT_NE(out.find(first), std::string::npos) << f.name << ": " << out;
    ASSERT_EQ(run(hwm() + " " + f.name + " --help", &out), 0) << f.name << ": " << out;
    EXPECT_NE(out.find(f.usage), std::string::npos) << f.name << ": " << out;
    EXPECT_EQ(out, cli::command_help(f.name));
  }
  // Every parameter's option is in the help of a watermark command (embed, extract or verify).
  const std::string marks = cli::command_help("embed") + cli::command_help("extract") + cli::command_help("verify");
  for (const ParamSpec& p : parameter_table())
    if (!p.flag.empty()) EXPECT_NE(marks.find("--" + p.flag + " "), std::string::npos) << "--" << p.flag;
  // Every command the dispatcher knows is in the table, and the top-level help lists each.
  std::string out;
  ASSERT_EQ(run(hwm() + " --help", &out), 0) << out;
  for (const cli::CommandForm& f : cli::command_table())
    EXPECT_NE(out.find(f.usage.substr(0, f.usage.find('\n'))), std::string::npos) << f.name;
  EXPECT_EQ(names.size(), 14u);
}

// A mistyped option is named (with the nearest one the command knows), a value option given without its value
// says so, the batch runner and the viewer have help entries, and hwm info checks --max-levels as every other
// command does.
TEST(CommandTable, MistypedOptionsAreNamed) {
  const std::string bunny = std::string(HWM_SOURCE_DIR) + "/assets/bunny_semiregular.off";
  std::string out;
  EXPECT_EQ(run(hwm() + " info " + bunny + " --jsn", &out), 2) << out;
  EXPECT_NE(out.find("unknown option --jsn (did you mean --json?)"), std::string::npos) << out;
  EXPECT_EQ(run(hwm() + " embed a.off b.off --bogus --key k --fragile", &out), 2) << out;
  EXPECT_NE(out.find("unknown option --bogus"), std::string::npos) << out;
  EXPECT_EQ(run(hwm() + " attack a.off b.off --seed 3 --noise", &out), 2) << out;
  EXPECT_NE(out.find("option --noise needs a value"), std::string::npos) << out;
  EXPECT_EQ(run(hwm() + " info " + bunny + " --max-levels 0", &out), 2) << out;
  EXPECT_NE(out.find("--max-levels must be"), std::string::npos) << out;
  ASSERT_EQ(run(hwm() + " help --batch", &out), 0) << out;
  EXPECT_EQ(out, cli::command_help("--batch"));
  ASSERT_EQ(run(hwm() + " help viewer", &out), 0) << out;
  EXPECT_EQ(out, cli::command_help(""));
}

// Every refused value of every parameter through the four parsers the routes use, in process: the command
// line's (parse_params over an argv), a params file's (params_from_json), a batch job's check and a GUI
// script's check, each before any work.
TEST(ParameterTable, EveryParserRefusesEveryOutOfRangeValueByName) {
  int cases = 0;
  for (const Case& c : refused_cases()) {
    const ParamSpec& p = *c.spec;
    const std::string what = p.key + " = " + c.value.dump();
    auto refused = [&](const std::function<void()>& f, const std::string& name) {
      try {
        f();
      } catch (const InvalidParameter& e) {
        EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << what << ": " << e.what();
        // The error carries the refused field's path, ending in the parameter's key.
        const std::string& f = e.field();
        EXPECT_TRUE(f.size() >= p.key.size() && f.compare(f.size() - p.key.size(), p.key.size(), p.key) == 0)
            << what << ": field '" << f << "'";
        return;
      }
      ADD_FAILURE() << what << ": accepted";
    };
    if (!p.flag.empty() && p.type != ParamSpec::Type::kBool && !c.text.empty()) {
      const std::string flag = "--" + p.flag;
      std::vector<std::string> words = {"hwm", "embed", "in.off", "out.off", flag, c.text};
      std::vector<char*> argv;
      for (std::string& w : words) argv.push_back(w.data());
      refused([&] {
        cli::Args args(static_cast<int>(argv.size()), argv.data(), 2, {});
        cli::parse_params(args);
      }, flag + (p.type == ParamSpec::Type::kChoice ? " takes" : " must"));
    }
    refused([&] {
      WatermarkParams s;
      cli::params_from_json(json{{p.key, c.value}}, s, "p.json");
    }, "p.json: " + p.key);
    refused([&] { app::check_batch_job(json{{"input", "m.off"}, {"params", {{p.key, c.value}}}}, "job.json"); },
            "job.json: " + p.key);
    refused([&] {
      app::check_viewer_script(json::array({{{"action", "params"}, {"params", {{p.key, c.value}}}}}), "s.json");
    }, "s.json: action 0 (params): " + p.key);
    ++cases;
  }
  EXPECT_GT(cases, 150);
}

// The same as processes, one refused value per parameter and route (0, negative, NaN, huge or the wrong type
// in turn): exit 2, the parameter named, nothing written (a batch job does not even make its folder; the
// viewer refuses the script before it opens a window).
TEST(ParameterTable, EveryRouteExitsTwoByNameAndWritesNothing) {
  const std::string dir = test::temp_dir("params_routes");
  const std::string mesh = test::shared("semiregular/ssp_bunny_random_subdiv_s3.obj");
  std::map<std::string, std::vector<Case>> by_key;
  for (const Case& c : refused_cases()) by_key[c.spec->key].push_back(c);
  int index = 0;
  for (const auto& [key, cases] : by_key) {
    const Case& c = cases[index++ % cases.size()];
    const ParamSpec& p = *c.spec;
    const std::string what = p.key + " = " + c.value.dump();
    std::string out;
    if (!p.flag.empty() && p.type != ParamSpec::Type::kBool) {
      const Case* cli = &c;
      for (const Case& d : cases)
        if (cli->text.empty()) cli = &d;
      const std::string o = dir + "/cli.off";
      const int rc = run(hwm() + " embed " + mesh + " " + o + " --key k --hc-text hi --fragile --" + p.flag + " '" + cli->text + "'", &out);
      EXPECT_EQ(rc, 2) << what << "\n" << out;
      EXPECT_NE(out.find("--" + p.flag + " "), std::string::npos) << what << "\n" << out;
      EXPECT_FALSE(fs::exists(o)) << what;
    }
    {
      const std::string pf = dir + "/params.json", o = dir + "/file.off";
      std::ofstream(pf) << json{{p.key, c.value}}.dump();
      const int rc = run(hwm() + " embed " + mesh + " " + o + " --key k --hc-text hi --params " + pf, &out);
      EXPECT_EQ(rc, 2) << what << "\n" << out;
      EXPECT_NE(out.find(pf + ": " + p.key), std::string::npos) << what << "\n" << out;
      EXPECT_FALSE(fs::exists(o)) << what;
    }
    {
      const std::string job = dir + "/job.json", od = dir + "/batch_out";
      std::ofstream(job) << json{{"input", mesh}, {"output_dir", od}, {"params", {{p.key, c.value}}},
                                 {"embed", {{"hc_text", "hi"}}}}.dump();
      const int rc = run(hwm() + " --batch " + job + " --quiet", &out);
      EXPECT_EQ(rc, 2) << what << "\n" << out;
      EXPECT_NE(out.find(job + ": " + p.key), std::string::npos) << what << "\n" << out;
      EXPECT_FALSE(fs::exists(od)) << what;
    }
    {
      const std::string script = dir + "/script.json", saved = dir + "/saved.off";
      std::ofstream(script) << json::array({{{"action", "open"}, {"file", mesh}},
                                            {{"action", "params"}, {"params", {{p.key, c.value}}}},
                                            {{"action", "embed"}},
                                            {{"action", "save"}, {"version", "watermarked"}, {"file", saved}},
                                            {{"action", "quit"}}}).dump();
      const int rc = run(hwm() + " --script " + script + " --script-report " + dir + "/report.json", &out);
      EXPECT_EQ(rc, 2) << what << "\n" << out;
      EXPECT_NE(out.find(script + ": action 1 (params): " + p.key), std::string::npos) << what << "\n" << out;
      EXPECT_FALSE(fs::exists(saved)) << what;
      EXPECT_FALSE(fs::exists(dir + "/report.json")) << what;
    }
  }
  EXPECT_GE(index, 25);
}

// 0 typed into the viewer's G field must leave the viewer alive, with the message beside the field and G at
// its last accepted value (the capacity line used to divide by G). While a field holds a refused value
// nothing is embedded (the value in force is not the one on screen); once the fields are mended, it is.
TEST(ParameterTable, TheViewerSurvivesGZeroTyped) {
  const std::string dir = test::temp_dir("params_gui");
  json script = json::array();
  script.push_back({{"action", "open"}, {"file", test::shared("semiregular/ssp_bunny_random_subdiv_s3.obj")}});
  script.push_back({{"action", "type"}, {"field", "G"}, {"value", "0"}});
  script.push_back({{"action", "frames"}, {"count", 3}});  // the info panel's capacity line is drawn every frame
  script.push_back({{"action", "type"}, {"field", "M"}, {"value", "-3"}});
  script.push_back({{"action", "type"}, {"field", "alpha_rob"}, {"value", "nan"}});
  script.push_back({{"action", "frames"}, {"count", 3}});
  script.push_back({{"action", "embed"}});  // refused: fields are red
  script.push_back({{"action", "frames"}, {"count", 3}});
  script.push_back({{"action", "quit"}});
  json mended = script;
  mended.erase(mended.size() - 1);
  mended.push_back({{"action", "type"}, {"field", "G"}, {"value", "40"}});
  mended.push_back({{"action", "type"}, {"field", "M"}, {"value", "32"}});
  mended.push_back({{"action", "type"}, {"field", "alpha_rob"}, {"value", "0.5"}});
  mended.push_back({{"action", "embed"}});
  mended.push_back({{"action", "frames"}, {"count", 3}});
  mended.push_back({{"action", "quit"}});
  std::ofstream(dir + "/script.json") << script.dump(1);
  std::string out;
  const int rc = run("cd " + dir + " && XDG_CONFIG_HOME=" + dir + "/config xvfb-run -a -s '-screen 0 1280x800x24' " + hwm() +
                         " --script script.json --script-report report.json", &out);
  ASSERT_EQ(rc, 0) << out;  // alive to the end
  const json r = json::parse(slurp(dir + "/report.json"));
  EXPECT_FALSE(r["failed"].get<bool>()) << r.dump(1).substr(0, 3000);
  EXPECT_EQ(r["field_errors"]["G"].get<std::string>(), "G must be an integer from 2 to 100000, not 0");
  EXPECT_EQ(r["field_errors"]["M"].get<std::string>(), "M must be an integer from 2 to 4096, not -3");
  EXPECT_EQ(r["field_errors"]["alpha_rob"].get<std::string>(), "alpha_rob must be a number in (0, 1], not nan");
  EXPECT_EQ(r["params"]["G"].get<int>(), 40);  // the last accepted values
  EXPECT_EQ(r["params"]["M"].get<int>(), 32);
  EXPECT_EQ(r["params"]["alpha_rob"].get<double>(), 0.5);
  EXPECT_FALSE(r["checks"].contains("watermarked")) << r.dump(1).substr(0, 2000);  // not embedded
  bool said = false;
  for (const auto& e : r["events"]) said |= e.get<std::string>().find("not embedded: G must be") != std::string::npos;
  EXPECT_TRUE(said) << r["events"].dump(1);

  std::ofstream(dir + "/mended.json") << mended.dump(1);
  ASSERT_EQ(run("cd " + dir + " && XDG_CONFIG_HOME=" + dir + "/config xvfb-run -a -s '-screen 0 1280x800x24' " + hwm() +
                    " --script mended.json --script-report mended_report.json", &out), 0) << out;
  const json m = json::parse(slurp(dir + "/mended_report.json"));
  EXPECT_TRUE(m["field_errors"].empty()) << m["field_errors"].dump();
  EXPECT_TRUE(m["checks"].contains("watermarked"));  // embedded once every field was accepted
}

}  // namespace
}  // namespace hwm
