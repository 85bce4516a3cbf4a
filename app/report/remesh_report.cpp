// The JSON of a remesh report (report/reports.h), shared by `hwm remesh`, --batch and the viewer's script report.
#include "report/reports.h"

namespace hwm::report {

nlohmann::json remesh_json(const RemeshReport& r, const RemeshOptions& o) {
  nlohmann::json levels = nlohmann::json::array();
  for (const LevelQuality& q : r.level_quality)
    levels.push_back({{"level", q.level}, {"vertices", q.vertices}, {"faces", q.faces}, {"min_angle_deg", q.min_angle_deg},
                      {"max_aspect", q.max_aspect}, {"flipped", q.flipped}});
  nlohmann::json tried = nlohmann::json::array();
  for (const RemeshTry& t : r.tried)
    tried.push_back({{"base_vertices", t.base_vertices}, {"hd_relative", t.hd_relative}, {"rms_relative", t.rms_relative},
                     {"min_angle_deg", t.min_angle_deg}, {"flipped", t.flipped}, {"met", t.met}, {"time_ms", t.ms}});
  return {{"base_vertices", r.base_vertices}, {"levels", r.levels}, {"vertices", r.vertices}, {"faces", r.faces},
          {"hd", r.hd}, {"rms", r.rms}, {"hd_relative", r.hd_relative}, {"rms_relative", r.rms_relative},
          {"min_angle_deg", r.min_angle_deg}, {"mean_min_angle_deg", r.mean_min_angle_deg}, {"max_aspect", r.max_aspect},
          {"mean_aspect", r.mean_aspect}, {"flipped", r.flipped}, {"time_ms", r.ms}, {"level_quality", levels},
          {"targets", {{"max_hd_relative", o.max_hd}, {"max_rms_relative", o.max_rms}, {"min_angle_deg", o.min_angle_deg},
                       {"max_flipped", o.max_flipped}}},
          {"targets_met", r.targets_met()}, {"missed", r.missed}, {"tried", tried}};
}

}  // namespace hwm::report
