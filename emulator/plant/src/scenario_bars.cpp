// SPDX-License-Identifier: MIT
// The scenario's `bars` section (docs/scenarios.md, "bars"): the front bar and the hands'
// grip schedule of the 3-D wearer, read strictly.
#include "scenario_reader.hpp"

namespace halemu::emu::scenario_yaml {

void ParseBars(const Source& src, StrictMap m, bool body_3d, BarsSpec* b) {
  {
    StrictMap f = m.Sub("front");
    b->front_present = f.Bool("present", b->front_present);
    b->front_height_m = f.Number("height_m", b->front_height_m, 0.5, 1.5, "m");
    b->front_x_m = f.Number("x_m", b->front_x_m, 0.1, 1.0, "m (ahead of the ankles)");
    f.Done();
  }
  b->reach_stiffness_N_per_m =
      m.Number("reach_stiffness_N_per_m", b->reach_stiffness_N_per_m, 10.0, 1e4, "N/m");
  b->reach_damping_Ns_per_m =
      m.Number("reach_damping_Ns_per_m", b->reach_damping_Ns_per_m, 0.0, 500.0, "N s/m");
  b->reach_force_N = m.Number("reach_force_N", b->reach_force_N, 1.0, 300.0, "N");
  b->capture_distance_m =
      m.Number("capture_distance_m", b->capture_distance_m, 0.005, 0.10, "m");
  const YAML::Node list = m.List("grips");
  if (list && list.size() > 0 && !body_3d) {
    Fail(src, list.Mark(), m.Key("grips"), "the hands are the 3-D body's (wearer.body: 3d)");
  }
  double last_s = 0.0;
  if (list) {
    for (std::size_t i = 0; i < list.size(); ++i) {
      StrictMap s(src, list[i], m.Key("grips") + "[" + std::to_string(i) + "]", list[i].Mark());
      GripStep step;
      step.line = s.Mark().is_null() ? 0 : s.Mark().line + 1;
      if (!s.Has("at_s")) Fail(src, s.Mark(), s.Key("at_s"), "missing (each grip step has one)");
      step.at_s = s.Number("at_s", 0.0, last_s, 3600.0, "s (in time order)");
      last_s = step.at_s;
      const std::string hand = s.Choice("hand", "", {"left", "right", "both"});
      step.left = hand != "right";
      step.right = hand != "left";
      const std::string grip = s.Choice("grip", "", {"release", "parallel", "front"});
      step.release = grip == "release";
      step.bar = grip == "front" ? GripBar::kFront : GripBar::kParallel;
      if (grip == "front" && !b->front_present) {
        Fail(src, s.Mark(), s.Key("grip"), "front needs bars.front.present: true");
      }
      s.Done();
      b->grips.push_back(step);
    }
  }
  m.Done();
}

}  // namespace halemu::emu::scenario_yaml
