// Every command's synopsis, kept once: `hwm --help`, `hwm COMMAND --help`, the `usage:` error of each command,
// docs/cli.md's command table and the README's command list are all printed from this table (`hwm help
// --markdown`, `hwm help --readme`; tests/test_parameters.cpp keeps the two documents equal to it).
#pragma once

#include <string>
#include <vector>

#include "core/error.h"

namespace hwm::cli {

// One form of a command. A command with two forms (extract blind and informed, stress-shapes with --list) has
// two entries of the same name, in the order its help prints them.
struct CommandForm {
  std::string name;         // "embed"; "" for the viewer, "--batch" for the batch runner
  std::string usage;        // the synopsis of the usage error and the README; continuation lines start with spaces
  std::string options;      // the rest of `hwm COMMAND --help` (every option), continuation lines; may be empty
  std::string summary;      // one line: `hwm --help` and the README
  std::string description;  // docs/cli.md's "what it does" (Markdown)
  std::string docs;         // where it is documented
};

const std::vector<CommandForm>& command_table();
bool is_command(const std::string& name);

// `hwm --help`: every command's first usage line and its summary, the shared options, the formats.
std::string usage_text();
// `hwm COMMAND --help`: each form's usage and options, and where it is documented.
std::string command_help(const std::string& name);
// The error a command throws for a wrong count of positionals: "usage: " and its forms' usage (exit 2).
InvalidParameter usage_error(const std::string& name);
// docs/cli.md's command table, and the README's command list (the fenced block under "## Commands").
std::string commands_markdown();
std::string commands_readme();

// hwm help [COMMAND] [--markdown | --readme]
int cmd_help(int argc, char** argv);

}  // namespace hwm::cli
