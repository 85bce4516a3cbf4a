// What the viewer and --batch do, as GL-free functions over meshes: load and analyse, embed, attack,
// extract and verify, measure. The GUI runs them on its worker thread and the batch runner calls them
// in sequence, so both give the same numbers for the same inputs.
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "attacks/attacks.h"
#include "cli/params.h"
#include "core/mesh_stats.h"
#include "io/mesh_asset.h"
#include "wavelet/level_stats.h"
#include "informed/informed.h"
#include "metrics/hausdorff.h"
#include "remesh/remesher.h"
#include "schemes/hierarchical.h"

namespace hwm::app {

// The watermark panel's contents (and a batch job's "key", "embed" and "params").
struct Settings {
  std::string key = "hwm demo key";
  bool robust = true;
  std::string robust_hex = "c0ffee0123456789";
  bool high_capacity = true;
  std::string hc_text = "hwm: hierarchical watermarking of semiregular meshes";
  bool fragile = true;
  WatermarkParams params;
  EmbedRequest request() const;  // throws ParameterError on a malformed payload
  Keys keys() const;             // throws ParameterError on an empty key
};

struct LoadedMesh {
  std::string path;
  Mesh mesh;
  MeshStats stats;
  Capacities capacities;
  bool semiregular = false;
  std::shared_ptr<const Hierarchy> hierarchy;  // for capacities at new parameters
  // The file as read (mesh_asset.h), so that a marked copy saved in the input's format keeps everything but
  // the positions; null for a mesh made in memory (a remesh).
  std::shared_ptr<const MeshAsset> asset;
  // The file's base colour at each vertex, three floats per vertex (mesh_asset.h surface_colors: a glTF's
  // texture, or vertex colours), for the "texture" map; empty with texture_note saying why.
  std::vector<float> texture;
  std::string texture_note;
};
// Saves `mesh` (a version of `source`: the watermarked or an attacked copy) to `path`: through the input's
// file when the connectivity is the input's and `path` has its format (UVs, normals, materials, seams kept),
// else with write_mesh; `notes` receives what the output does not carry or what the writing changed.
void save_version(const LoadedMesh& source, const Mesh& mesh, const std::string& path, const WriteOptions& wo,
                  std::vector<std::string>* notes = nullptr);
// Reads and analyses; a mesh that is not semiregular loads (stats.reason says why) but cannot be marked.
LoadedMesh load_mesh_file(const std::string& path, const WatermarkParams& params, Progress& progress = null_progress());
// Analyses a mesh already in memory (after a remesh) as load_mesh_file does.
LoadedMesh describe_mesh(Mesh mesh, const std::string& path, const WatermarkParams& params);
// The remesh panel and the batch "remesh" field: optionally normalised, remeshed (with `automatic`, through
// remesh_auto's search of the base size), then described.
LoadedMesh remesh_mesh(const Mesh& input, const std::string& path, const RemeshOptions& o, bool normalize,
                       const WatermarkParams& params, RemeshReport& report, Progress& progress = null_progress(),
                       const AutoBase* automatic = nullptr);

std::vector<float> to_floats(const std::vector<double>& v);
// The per-vertex displacement maps of an embedding for the renderers: robust, high_capacity, fragile, total (Fig. 9).
std::map<std::string, std::vector<float>> displacement_maps(const EmbedReport& r);

struct Embedded {
  Mesh mesh;
  EmbedReport report;
  double ms = 0;
};
Embedded embed_mesh(const Mesh& original, const Settings& s, Progress& progress = null_progress());

struct MarksRead {
  Extraction extraction;
  nlohmann::json json;          // as `hwm extract --json`
  // Per vertex, for the authentication map (Fig. 12): engine::kAuthValid, kAuthInvalid, or kAuthLost where the
  // 1-to-4 structure is gone (partial analysis).
  std::vector<float> invalid;
  double ms = 0;
};
// Extracts all three marks; throws NotSemiregularError when the structure is gone.
MarksRead read_marks(const Mesh& mesh, const Settings& s, Progress& progress = null_progress());

// Informed extraction of the robust mark (docs/informed.md): `suspect` of any connectivity against the owner's
// semiregular `reference`. A suspect that does not match is reported in the JSON (registration.matched false).
struct InformedMarksRead {
  InformedExtraction extraction;
  nlohmann::json json;           // as `hwm extract SUSPECT --reference REF --json`
  Mesh aligned;                  // the suspect moved onto the reference (empty when it did not match)
  std::vector<float> distance;   // per reference vertex: distance to the suspect surface (0 where erased)
  std::vector<float> erased;     // per reference vertex: 1 where the suspect has no surface
  double ms = 0;
};
// Throws NotSemiregularError naming the reference when it has no level.
InformedMarksRead read_marks_informed(const Mesh& suspect, const Mesh& reference, const Settings& s,
                             Progress& progress = null_progress());

// Fragile localisation against an attacked region: true positives are region vertices flagged invalid.
struct Localisation {
  int region = 0, flagged = 0, true_positive = 0, false_positive = 0;
  double tpr = 0, fpr = 0;
};
Localisation localisation(const std::vector<std::uint8_t>& region, const std::vector<float>& invalid);

nlohmann::json distance_json(const MeshDistance& d);

// The distortion of `mesh` against `reference`: Metro-style HD / MRMS and, with `perceptual`, MSDM (when the
// two share connectivity; its local values give the "msdm" map) and MSDM2 (any connectivity; `reference` is
// the original). The viewer's embed and attack jobs and a batch job's "msdm" option.
struct Distortion {
  MeshDistance distance;
  bool perceptual = false;
  std::optional<double> msdm;
  std::vector<float> msdm_local;  // per vertex of `mesh` (empty without msdm)
  double msdm2 = 0, msdm2_original_to_degraded = 0, msdm2_degraded_to_original = 0;
  // Why MSDM / MSDM2 were not measured although asked (empty when they were, or were not asked).
  std::string perceptual_skipped;
};
// MSDM and MSDM2 (`perceptual`) are skipped, with the reason, when one mesh's bounding box is over 100 times
// the other's: their neighbourhoods are fractions of the box, so a few vertices thrown far away (a 1e9 local
// noise) make every neighbourhood the whole mesh and the measure quadratic (minutes at 16k vertices), and
// its value meaningless. HD and MRMS are always measured.
Distortion measure_distortion(const Mesh& reference, const Mesh& mesh, bool perceptual,
                              Progress& progress = null_progress());
// distance_json plus msdm (when measured) and msdm2 with its two directions.
nlohmann::json distortion_json(const Distortion& d);

}  // namespace hwm::app
