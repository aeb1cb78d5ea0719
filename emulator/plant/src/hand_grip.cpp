// SPDX-License-Identifier: MIT
#include "halemu/emu/hand_grip.hpp"

namespace halemu::emu {

const char* GripStateName(GripState state) {
  switch (state) {
    case GripState::kHeld:
      return "held";
    case GripState::kReleased:
      return "released";
    case GripState::kReaching:
      return "reaching";
  }
  return "?";
}

void GripSchedule::Reset() {
  next_ = 0;
  hands_ = {};
}

void GripSchedule::Update(double t_s, std::array<bool, 2>* changed) {
  changed->fill(false);
  while (next_ < spec_.grips.size() && spec_.grips[next_].at_s <= t_s) {
    const GripStep& step = spec_.grips[next_++];
    for (int side = 0; side < 2; ++side) {
      if (!(side == 0 ? step.left : step.right)) continue;
      HandGrip& hand = hands_[static_cast<std::size_t>(side)];
      // (a step that asks for what the hand already does changes nothing: a held hand
      // asked to reach for the bar it holds keeps holding it)
      const HandGrip want{step.release ? GripState::kReleased : GripState::kReaching,
                          step.release ? hand.bar : step.bar};
      if (hand.state == GripState::kHeld && !step.release && hand.bar == step.bar) continue;
      if (hand.state == want.state && hand.bar == want.bar) continue;
      hand = want;
      (*changed)[static_cast<std::size_t>(side)] = true;
    }
  }
}

}  // namespace halemu::emu
