// SPDX-License-Identifier: MIT
#pragma once

/// The `schema_version` each JSON output of halemu carries, one per file: the same number as
/// the `const` of its schema in docs/schemas/ (tests/tools/schema_check.py holds them equal).
/// Raised when a key is renamed, removed or changes its type or meaning; a new key is not a
/// new version (readers ignore keys they do not know, the schemas allow them).
namespace halemu::emu {

/// summary.json (docs/schemas/summary.schema.json).
inline constexpr int kSummarySchemaVersion = 1;
/// comparison.json (docs/schemas/comparison.schema.json).
inline constexpr int kComparisonSchemaVersion = 1;
/// campaign.json (docs/schemas/campaign.schema.json).
inline constexpr int kCampaignSchemaVersion = 1;
/// population.json (docs/schemas/population.schema.json).
inline constexpr int kPopulationSchemaVersion = 1;
/// trace.units.json (docs/schemas/trace-units.schema.json).
inline constexpr int kTraceUnitsSchemaVersion = 1;

}  // namespace halemu::emu
