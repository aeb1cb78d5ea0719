// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <string>

/// The referee rule of `halemu compare --backends A,B,C` (docs/engines.md, "Three engines: the
/// referee"): each pair of engines is compared as two engines are; when two engines disagree,
/// the third decides. Pure function of the three pair results.
namespace halemu::emu::compare {

/// The outcome of a three-engine comparison.
struct RefereeDecision {
  /// "consistent" (all three pairs agree), "decided" (two engines agree with each other and
  /// the third disagrees with both: the third is the outlier, the two agreeing engines'
  /// result stands), "undecided" (two engines disagree and the third agrees with both: it
  /// cannot tell which is right), "inconsistent" (no two engines agree), "incomplete" (a run
  /// of some engine is missing or cut short).
  std::string result;
  int outlier = -1;  ///< index 0..2 of the outvoted engine ("decided"), else -1
  /// The engine whose agreement decided it: for a disagreeing pair (i, j), the third k
  /// ("decided" when the outlier is i or j; "undecided"), else -1.
  int referee = -1;
  std::string explanation;  ///< one sentence naming the engines, for the report and stdout
};

/// Pair order: (0, 1), (0, 2), (1, 2). `consistent[p]`: pair p agrees; `complete[p]`: every
/// run of both engines of pair p was read back and reached the scenario's duration.
RefereeDecision Referee(const std::array<std::string, 3>& backends,
                        const std::array<bool, 3>& consistent, const std::array<bool, 3>& complete);

/// Exit code of `halemu compare` for a decision: 0 for "consistent" and "decided" (the
/// majority of the engines agrees on everything, the report names the outlier), 1 otherwise.
int RefereeExitCode(const RefereeDecision& d);

}  // namespace halemu::emu::compare
