// Running a subcommand in-process, as the Python module does (app/python/): its input meshes given from
// memory by name instead of read from files, the mesh it makes kept in memory (and written only when its
// output is a real path), what it prints captured, and a Progress that reports and cancels its work. Outside
// such a run (the hwm executable) every function here reads, writes and prints as before.
//
// The context is per thread: a command runs on one thread, and two Python threads may run two at once.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/progress.h"
#include "io/mesh_asset.h"
#include "io/mesh_io.h"

namespace hwm::cli {

// The name that stands for "no file": an output given this name is only kept in memory.
inline constexpr const char* kMemoryOutput = "<memory>";

struct CommandContext {
  // Input meshes by the name the command is given as its path ("<array>", or any name a caller picks).
  std::map<std::string, std::shared_ptr<const Mesh>> inputs;
  // The mesh the command made (embed, attack, normalize, remesh), whether or not it was also written.
  std::optional<Mesh> output;
  // What the command printed on stdout (its text or its --json), and its warnings (what goes to stderr).
  std::string printed;
  std::vector<std::string> warnings;
  Progress* progress = nullptr;
};

// Makes `context` the current thread's for its lifetime.
class ScopedCommandContext {
 public:
  explicit ScopedCommandContext(CommandContext& context);
  ~ScopedCommandContext();
  ScopedCommandContext(const ScopedCommandContext&) = delete;
  ScopedCommandContext& operator=(const ScopedCommandContext&) = delete;

 private:
  CommandContext* previous_;
};

CommandContext* command_context();
// The context's progress, or null_progress() outside a context.
Progress& command_progress();

// read_mesh / read_asset, except that a name the context holds is taken from memory: welded and validated as
// `options` ask (a mesh from memory has no file to keep, so the asset keeps nothing).
Mesh read_input(const std::string& path, const ReadOptions& options);
Mesh read_input_asset(const std::string& path, const ReadOptions& options, MeshAsset& asset);
// True when `out` is kMemoryOutput: the command keeps its mesh in memory and writes no file.
bool memory_output(const std::string& out);
// Keeps the command's result in the context (a no-op outside one).
void keep_output(const Mesh& mesh);
// A warning: on stderr as "hwm COMMAND: TEXT", or into the context's warnings.
void warn(const std::string& command, const std::string& text);

}  // namespace hwm::cli
