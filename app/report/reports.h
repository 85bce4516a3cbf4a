// The JSON reports that the command line, --batch, the viewer's script reports and the Python module share:
// what an embedding did, what an extraction read (blind and informed), the fragile verification, a remesh
// report, and the texts a payload reads back as. One function per report, so every route names a field alike.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "informed/informed.h"
#include "remesh/remesher.h"
#include "schemes/hierarchical.h"

namespace hwm::report {

// Text a user would read: valid UTF-8 with no control character but tab and line breaks.
bool printable(const std::vector<std::uint8_t>& bytes);
// A payload embedded with --robust-text reads back as that text: whole bytes that are printable() text.
std::optional<std::string> robust_text(const Bits& bits);
// The fragile mark's storage tolerance in words ("vertex moves up to ... (float32, ...)").
std::string tolerance_text(const FragileSteps& s);

nlohmann::json displacement_json(const Displacement& d);
// What the coded high-capacity mark is made to survive (`sigma`, `noise`, `noise_percent`, `quantization_bits`).
nlohmann::json survival_json(const CodedSurvival& s);
// The fragile steps an embedding used, as reports show them and as params files save them beside the parameters
// ("fragile_steps", read back by cli::fragile_steps_from_json) so that verification quantises with exactly them.
nlohmann::json fragile_steps_json(const FragileSteps& s);
// What an embedding did, mark by mark (every mark's object, whether it was asked for or not): `levels`,
// `robust.{edges_used, repetitions, delta, displacement}`, `high_capacity.{level, G, capacity_bits, used_bits,
// groups_used, displacement}`, `fragile.{edges, unguaranteed_edges, unmarked_edges, delta_theta, delta_r, steps,
// displacement}`, `displacement`, `unrepresentable_points`. `hwm embed --json` and --batch's "embed" add to it.
nlohmann::json embed_json(const EmbedReport& r);
// The JSON of `hwm extract` (robust.bits / correlation / ber, high_capacity.text / hex / intact, fragile.*).
nlohmann::json extraction_json(const Extraction& x, int robust_bits);
nlohmann::json fragile_json(const FragileVerification& v, bool with_ids);
// The JSON of `hwm extract SUSPECT --reference REF` (registration, robust).
nlohmann::json informed_json(const InformedExtraction& x, int robust_bits);
// The symmetry the registration found and how the pose among its images was chosen, in words ("" when the
// reference has none).
std::string symmetry_text(const InformedExtraction& x);
// The JSON of a remesh report (quality, level by level, the targets and what missed them, the sizes tried).
nlohmann::json remesh_json(const RemeshReport& r, const RemeshOptions& o);

}  // namespace hwm::report
