#include "cli/command_context.h"

#include <cstdio>

#include "core/error.h"

namespace hwm::cli {

namespace {
thread_local CommandContext* current = nullptr;
}

ScopedCommandContext::ScopedCommandContext(CommandContext& context) : previous_(current) { current = &context; }
ScopedCommandContext::~ScopedCommandContext() { current = previous_; }

CommandContext* command_context() { return current; }

Progress& command_progress() { return current && current->progress ? *current->progress : null_progress(); }

Mesh read_input(const std::string& path, const ReadOptions& options) {
  if (!current) return read_mesh(path, options);
  const auto it = current->inputs.find(path);
  if (it == current->inputs.end()) return read_mesh(path, options);
  Mesh m = *it->second;
  if (static_cast<long long>(m.points.size()) > options.max_vertices)
    throw MeshError(path + ": " + std::to_string(m.points.size()) + " vertices is over the limit of " +
                    std::to_string(options.max_vertices) + " (raise it with --max-vertices if the mesh is genuine)");
  weld_mesh(m, options);
  if (options.validate) validate_mesh(m, path, options.opposites);
  return m;
}

Mesh read_input_asset(const std::string& path, const ReadOptions& options, MeshAsset& asset) {
  if (!current || !current->inputs.count(path)) return read_asset(path, options, asset);
  asset = MeshAsset();
  asset.path = path;
  return read_input(path, options);
}

bool memory_output(const std::string& out) { return out == kMemoryOutput; }

void keep_output(const Mesh& mesh) {
  if (current) current->output = mesh;
}

void warn(const std::string& command, const std::string& text) {
  if (current) current->warnings.push_back(text);
  else std::fprintf(stderr, "hwm %s: %s\n", command.c_str(), text.c_str());
}

}  // namespace hwm::cli
