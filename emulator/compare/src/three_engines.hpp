// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include "halemu/emu/compare/referee.hpp"
#include "halemu/emu/compare/runner.hpp"

/// The three-engine end of `halemu compare` (internal to emulator/compare): each pair of
/// engines compared as two engines are, into DIR/pairs/<A>-vs-<B>/ (comparison.json,
/// comparison.md, report.html), then the referee's decision in DIR/comparison.json and
/// DIR/comparison.md (docs/engines.md, "Three engines: the referee").
namespace halemu::emu::compare {

/// Compares the three engines' runs (read back) and writes every file; prints the result on
/// stdout. Returns the exit code (RefereeExitCode; kExitBadInput if a file cannot be
/// written or a run could not be made). `interrupted`: a signal stopped the runs.
int FinishThreeEngines(const CompareSetup& setup, const std::string& dir,
                       const std::vector<EngineRuns>& engines, const Tolerances& tol,
                       bool setup_broken, bool interrupted);

}  // namespace halemu::emu::compare
