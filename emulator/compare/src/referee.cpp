// SPDX-License-Identifier: MIT
// The referee of a three-engine comparison (referee.hpp).
#include "halemu/emu/compare/referee.hpp"

namespace halemu::emu::compare {
namespace {

// The engines of pair p: (0, 1), (0, 2), (1, 2).
constexpr int kPairFirst[3] = {0, 0, 1};
constexpr int kPairSecond[3] = {1, 2, 2};

}  // namespace

RefereeDecision Referee(const std::array<std::string, 3>& backends,
                        const std::array<bool, 3>& consistent,
                        const std::array<bool, 3>& complete) {
  RefereeDecision d;
  if (!(complete[0] && complete[1] && complete[2])) {
    d.result = "incomplete";
    d.explanation = "a run is missing or was cut short: no decision";
    return d;
  }
  const int agreeing = static_cast<int>(consistent[0]) + static_cast<int>(consistent[1]) +
                       static_cast<int>(consistent[2]);
  if (agreeing == 3) {
    d.result = "consistent";
    d.explanation = "all three engines agree";
    return d;
  }
  if (agreeing == 0) {
    d.result = "inconsistent";
    d.explanation = "no two engines agree";
    return d;
  }
  if (agreeing == 1) {
    // one agreeing pair (i, j): the third engine k disagrees with both and is outvoted. When
    // the agreeing pair is not the primary one (0, 1), the primary pair disagreed and engine
    // 2 decided by siding with one of them
    int p = 0;
    while (!consistent[p]) ++p;
    const int i = kPairFirst[p], j = kPairSecond[p];
    const int k = 3 - i - j;
    d.result = "decided";
    d.outlier = k;
    std::string how;
    if (p != 0) {
      d.referee = 2;
      how = " (" + backends[0] + " and " + backends[1] + " disagreed; the referee " +
            backends[2] + " sided with " + backends[i] + ")";
    }
    d.explanation = backends[i] + " and " + backends[j] + " agree, " + backends[k] +
                    " disagrees with both: " + backends[k] + " is the outlier" + how;
    return d;
  }
  // two agreeing pairs: the disagreeing pair's third engine agrees with both of them
  int p = 0;
  while (consistent[p]) ++p;
  const int i = kPairFirst[p], j = kPairSecond[p];
  const int k = 3 - i - j;
  d.result = "undecided";
  d.referee = k;
  d.explanation = backends[i] + " and " + backends[j] + " disagree; the referee " + backends[k] +
                  " agrees with both, so it cannot tell which is right";
  return d;
}

int RefereeExitCode(const RefereeDecision& d) {
  return d.result == "consistent" || d.result == "decided" ? 0 : 1;
}

}  // namespace halemu::emu::compare
