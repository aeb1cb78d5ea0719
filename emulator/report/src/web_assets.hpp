// SPDX-License-Identifier: MIT
#pragma once

/// The web/ bundles (esbuild output), embedded at build time by embed_assets.cmake into the
/// generated web_assets.cpp (internal).
namespace halemu::emu::report::assets {

extern const char kReportJs[];    ///< web/src/report.js bundled with ECharts
extern const char kReportCss[];   ///< its styles
extern const char kMonitorJs[];   ///< web/src/monitor.js bundled
extern const char kMonitorCss[];  ///< its styles
extern const char kCompareJs[];   ///< web/src/compare.js bundled (halemu compare's report)
extern const char kCompareCss[];  ///< its styles
extern const char kCampaignJs[];  ///< web/src/campaign.js bundled (halemu campaign's report)
extern const char kCampaignCss[]; ///< its styles

}  // namespace halemu::emu::report::assets
