#include "viewer/script.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "cli/attack_params.h"
#include "cli/json_values.h"
#include "cli/params.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "engine/colormap.h"
#include "render/scene.h"
#include "viewer/synthetic_input.h"

namespace hwm::app {

using nlohmann::json;

namespace {

struct Checker {
  const json& a;
  std::string where;

  [[noreturn]] void fail(const std::string& problem) const { throw InvalidParameter(where + ": " + problem); }
  void allow(std::initializer_list<const char*> fields) const {
    for (const auto& [k, v] : a.items()) {
      bool known = k == "action";
      for (const char* f : fields) known = known || k == f;
      if (!known) fail("unknown field \"" + k + "\"");
    }
  }
  void string(const char* f, bool required) const {
    if (!a.contains(f)) {
      if (required) fail("needs \"" + std::string(f) + "\"");
      return;
    }
    if (!a[f].is_string()) fail("\"" + std::string(f) + "\" must be a string");
  }
  void boolean(const char* f) const {
    if (a.contains(f) && !a[f].is_boolean()) fail("\"" + std::string(f) + "\" must be true or false");
  }
  void number(const char* f) const {  // read as a float by the viewer
    if (!a.contains(f)) return;
    try {
      cli::json_float(a[f], f);
    } catch (const InvalidParameter& e) {
      fail(e.what());
    }
  }
  void integer(const char* f, int lo, int hi) const {
    try {
      cli::json_int(a, f, 0, lo, hi);
    } catch (const InvalidParameter& e) {
      fail(e.what());
    }
  }
  void version(const char* f) const {
    if (!a.contains(f)) return;
    string(f, true);
    const std::string v = a[f].get<std::string>();
    for (const char* n : kVersionNames)
      if (v == n) return;
    fail("unknown version \"" + v + "\" (original, watermarked, attacked, reference, aligned suspect or compared attack)");
  }
};

}  // namespace

namespace {

// Actions that read or write a file: open, save_params / load_params, shot, screenshot, render, save.
// False for an action of another group.
bool check_file_action(const Checker& c, const std::string& act) {
  const json& a = c.a;
  if (act == "open") {
    c.allow({"file"}), c.string("file", true);
  } else if (act == "save_params" || act == "load_params") {
    c.allow({"file"}), c.string("file", true);
  } else if (act == "shot") {
    c.allow({"file", "scale"}), c.string("file", true), c.integer("scale", 1, 8);
  } else if (act == "screenshot") {
    c.allow({"file", "while_busy"}), c.string("file", true), c.boolean("while_busy");
  } else if (act == "render") {
    c.allow({"file", "width", "height"}), c.string("file", true), c.integer("width", 1, 16384), c.integer("height", 1, 16384);
  } else if (act == "save") {
    c.allow({"version", "file", "overwrite"}), c.string("file", true), c.boolean("overwrite");
    if (!a.contains("version")) c.fail("needs \"version\"");
    c.version("version");
  } else {
    return false;
  }
  return true;
}

// Actions that set up or run the work: payloads, parameters, keys, embedding, extraction, attacks, the remesh.
// False for an action of another group.
bool check_work_action(const Checker& c, const std::string& act) {
  const json& a = c.a;
  if (act == "cancel") {
    c.allow({"when_phase"}), c.string("when_phase", false);
  } else if (act == "embed" || act == "extract" || act == "expect_busy" || act == "quit" ||
             act == "reset_params" || act == "copy_command" || act == "scroll" || act == "undo" || act == "redo") {
    c.allow({});
  } else if (act == "extract_reference") {
    c.allow({"reference", "version"}), c.string("reference", false), c.version("version");
  } else if (act == "attack") {
    c.allow({"attack"});
    if (!a.contains("attack")) c.fail("needs \"attack\"");
    try {
      cli::attack_from_json(a["attack"], c.where);
    } catch (const InvalidParameter&) {
      throw;
    } catch (const ParameterError& e) {
      throw InvalidParameter(e.what());
    } catch (const json::exception& e) {
      c.fail(e.what());
    }
  } else if (act == "params") {
    c.allow({"params"});
    if (!a.contains("params")) c.fail("needs \"params\"");
    WatermarkParams p;
    cli::params_from_json(a["params"], p, c.where);  // the viewer runs it the same way, all or nothing
  } else if (act == "type") {
    c.allow({"field", "value"}), c.string("field", true);
    if (!find_parameter(a["field"].get<std::string>())) c.fail("no parameter field \"" + a["field"].get<std::string>() + "\"");
    if (!a.contains("value") || !(a["value"].is_string() || a["value"].is_number() || a["value"].is_boolean()))
      c.fail("\"value\" must be what is typed: a string or a number");
  } else if (act == "remesh") {
    c.allow({"base_vertices", "levels", "min_angle_deg", "budget_s"}), c.integer("levels", 1, 8);
    if (!(a.contains("base_vertices") && a["base_vertices"] == "auto")) c.integer("base_vertices", 4, 100000000);
    c.number("min_angle_deg"), c.number("budget_s");
    if (a.value("min_angle_deg", 1.0) < 0 || a.value("min_angle_deg", 1.0) > 20) c.fail("\"min_angle_deg\" must be in [0, 20]");
    if (!(a.value("budget_s", 300.0) > 0)) c.fail("\"budget_s\" must be positive");
  } else if (act == "frames") {
    c.allow({"count"}), c.integer("count", 0, 1000000);
  } else if (act == "msdm") {
    c.allow({"on"}), c.boolean("on");
  } else if (act == "key") {
    c.allow({"key"}), c.string("key", true);
    static const std::set<std::string> keys = {"ctrl+o", "ctrl+s", "ctrl+q", "ctrl+z", "ctrl+y", "f", "home", "space", "w", "f1",
                                               "0", "1", "2", "3", "4", "5", "6", "7", "8", "9"};
    if (!keys.count(a["key"].get<std::string>())) c.fail("unknown key \"" + a["key"].get<std::string>() + "\"");
  } else if (act == "payload") {
    c.allow({"robust", "text"}), c.string("robust", false), c.string("text", false);
    if (a.contains("robust")) {
      const std::string hex = a["robust"].get<std::string>();
      if (hex.empty() || hex.size() > 128 || hex.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
        c.fail("\"robust\" must be 1 to 128 hexadecimal digits");
    }
  } else if (act == "wait_phase") {
    c.allow({"phase"}), c.string("phase", true);
  } else {
    return false;
  }
  return true;
}

// Actions on the view: maps, colours, camera presets, panels, the UI scale, picking a vertex.
// False for an action of another group.
bool check_view_action(const Checker& c, const std::string& act) {
  const json& a = c.a;
  if (act == "view") {
    c.allow({"left", "right", "side_by_side", "map", "wireframe", "flat", "colormap", "yaw", "pitch", "range", "preset",
             "moving_frames", "light", "background"});
    if (a.contains("light") && !(a["light"] == "headlight" || a["light"] == "fixed"))
      c.fail("\"light\" takes headlight or fixed");
    if (a.contains("background") && !(a["background"].is_array() && a["background"].size() == 3 &&
                                      std::all_of(a["background"].begin(), a["background"].end(),
                                                  [](const json& x) { return x.is_number() && x >= 0 && x <= 1; })))
      c.fail("\"background\" must be [r, g, b] in 0..1");
    c.integer("moving_frames", 0, 1000000);
    if (a.contains("preset")) {
      c.string("preset", true);
      static const std::set<std::string> presets = {"front", "back", "left", "right", "top", "bottom"};
      if (!presets.count(a["preset"].get<std::string>()))
        c.fail("unknown preset \"" + a["preset"].get<std::string>() + "\" (front, back, left, right, top, bottom)");
    }
    if (a.contains("range")) {
      c.string("range", true);
      const std::string r = a["range"].get<std::string>();
      if (r != "auto" && r != "fixed" && r != "symmetric") c.fail("\"range\" takes auto, fixed or symmetric");
    }
    c.version("left"), c.version("right"), c.boolean("side_by_side"), c.boolean("wireframe"), c.boolean("flat");
    c.number("yaw"), c.number("pitch");
    if (a.contains("map")) {
      c.string("map", true);
      bool known = false;
      for (const char* m : kMapNames) known = known || a["map"].get<std::string>() == m;
      if (!known) c.fail("unknown map \"" + a["map"].get<std::string>() + "\"");
    }
    if (a.contains("colormap")) {
      c.string("colormap", true);
      try {
        engine::colormap_from_name(a["colormap"].get<std::string>());
      } catch (const std::invalid_argument& e) {  // engine/'s error
        c.fail(e.what());
      }
    }
  } else if (act == "pick") {
    c.allow({"x", "y", "vertex", "version", "centre"}), c.boolean("centre"), c.version("version");
    if (a.contains("vertex")) {
      c.integer("vertex", 0, 2147483647);
      if (a.contains("x") || a.contains("y")) c.fail("takes a \"vertex\" or a pixel \"x\", \"y\", not both");
    } else {
      if (!a.contains("x") || !a.contains("y")) c.fail("needs a \"vertex\" or a pixel \"x\" and \"y\"");
      c.number("x"), c.number("y");
    }
  } else if (act == "panels") {
    c.allow({"only"});
    if (a.contains("only")) {
      static const std::set<std::string> names = {"Info", "Watermark", "Attack", "View", "Results", "Messages"};
      if (!a["only"].is_array()) c.fail("\"only\" must be a list of panel names");
      for (const auto& n : a["only"])
        if (!n.is_string() || !names.count(n.get<std::string>()))
          c.fail("\"only\" takes Info, Watermark, Attack, View, Results and Messages");
    }
  } else if (act == "ui_scale") {
    c.allow({"scale"});
    if (!a.contains("scale")) c.fail("needs \"scale\"");
    c.number("scale");
    const float s = cli::json_float(a["scale"], "scale");
    if (!(s >= 0.75f && s <= 2.5f)) c.fail("\"scale\" must be from 0.75 to 2.5");
  } else {
    return false;
  }
  return true;
}

// Synthetic input: clicks and wheel turns, typed text, key presses, drags.
// False for an action of another group.
bool check_input_action(const Checker& c, const std::string& act) {
  const json& a = c.a;
  if (act == "click" || act == "wheel") {
    c.allow({"widget", "x", "y", "button", "shift", "double", "turns", "while_busy"});
    c.string("widget", false), c.number("x"), c.number("y"), c.integer("button", 0, 2), c.boolean("shift");
    c.boolean("double"), c.number("turns"), c.boolean("while_busy");
    if (a.contains("widget") == (a.contains("x") || a.contains("y")))
      c.fail("takes a \"widget\" (its label) or a pixel \"x\" and \"y\"");
    if (!a.contains("widget") && !(a.contains("x") && a.contains("y"))) c.fail("needs both \"x\" and \"y\"");
  } else if (act == "type_text") {
    c.allow({"widget", "text", "enter"}), c.string("widget", false), c.string("text", true), c.boolean("enter");
  } else if (act == "press") {
    c.allow({"key", "ctrl", "shift", "while_busy"}), c.string("key", true), c.boolean("ctrl"), c.boolean("shift");
    c.boolean("while_busy");
    if (key_code(a["key"].get<std::string>()) < 0)
      c.fail("unknown key \"" + a["key"].get<std::string>() + "\" (a to z, 0 to 9, enter, escape, tab, space, "
             "backspace, delete, home, end, left, right, up, down, f1 to f12)");
  } else if (act == "drag") {
    c.allow({"from", "to", "button", "steps"}), c.integer("button", 0, 2), c.integer("steps", 1, 1000);
    for (const char* f : {"from", "to"})
      if (!a.contains(f) || !a[f].is_array() || a[f].size() != 2 || !a[f][0].is_number() || !a[f][1].is_number())
        c.fail("\"" + std::string(f) + "\" must be a pixel [x, y]");
  } else {
    return false;
  }
  return true;
}

// Expectations on the viewer's state: a parameter, the map, the history, a widget.
// False for an action of another group.
bool check_expect_action(const Checker& c, const std::string& act) {
  const json& a = c.a;
  if (act == "expect") {
    c.allow({"param", "value", "map", "left", "error_shown", "history"}), c.string("param", false), c.string("map", false);
    c.integer("history", 0, 1000);
    c.version("left"), c.boolean("error_shown"), c.number("value");
    if (a.contains("param") != a.contains("value")) c.fail("\"param\" and \"value\" go together");
    if (a.contains("param") && !find_parameter(a["param"].get<std::string>()))
      c.fail("no parameter \"" + a["param"].get<std::string>() + "\"");
  } else if (act == "history") {
    // 1-based positions in the history list
    c.allow({"show", "compare", "drop"});
    c.integer("show", 1, 1000), c.integer("compare", 1, 1000), c.integer("drop", 1, 1000);
    if (a.size() != 2) c.fail("takes one of \"show\", \"compare\" or \"drop\" with a position");
  } else if (act == "expect_widget") {
    c.allow({"widget", "enabled", "shown"}), c.string("widget", true), c.boolean("enabled"), c.boolean("shown");
  } else {
    return false;
  }
  return true;
}

}  // namespace

void check_viewer_script(const json& script, const std::string& where) {
  if (!script.is_array()) throw InvalidParameter(where + ": a script must be a JSON array of actions");
  for (size_t i = 0; i < script.size(); ++i) {
    const json& a = script[i];
    const std::string at = where + ": action " + std::to_string(i);
    if (!a.is_object() || !a.contains("action") || !a["action"].is_string())
      throw InvalidParameter(at + ": an action is an object with an \"action\" name");
    const std::string act = a["action"].get<std::string>();
    const Checker c{a, at + " (" + act + ")"};
    if (!check_file_action(c, act) && !check_work_action(c, act) && !check_view_action(c, act) &&
        !check_input_action(c, act) && !check_expect_action(c, act))
      throw InvalidParameter(at + ": unknown action \"" + act + "\"");
  }
}

json read_viewer_script(const std::string& path) {
  json script;
  try {
    script = json::parse(read_file(path));
  } catch (const json::exception& e) {
    throw InvalidParameter(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  check_viewer_script(script, path);
  return script;
}

}  // namespace hwm::app
