// GUI scripts (`hwm --script ACTIONS.json`, docs/viewer.md): the action list that drives the viewer in GUI
// tests and demos. check_viewer_script checks a whole script before the viewer runs any of it: the action
// names, each action's fields and their types, parameters through the library's parameter table, attacks,
// versions, maps and colormaps; the fuzz target fuzz_script feeds it arbitrary JSON.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace hwm::app {

// The meshes the viewer holds, by the names scripts and the version combo use.
// "compared attack": an earlier attack from the history, shown beside the current one.
inline constexpr const char* kVersionNames[] = {"original", "watermarked", "attacked", "reference", "aligned suspect",
                                                "compared attack"};
inline constexpr int kVersionCount = 6;

// Throws InvalidParameter("WHERE: action N (NAME): problem").
void check_viewer_script(const nlohmann::json& script, const std::string& where);
// Reads and checks a script file; throws InvalidParameter naming the file.
nlohmann::json read_viewer_script(const std::string& path);

}  // namespace hwm::app
