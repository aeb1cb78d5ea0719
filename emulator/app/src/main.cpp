// SPDX-License-Identifier: MIT
// halemu: the HAL hardware-in-the-loop emulator's command line. One subcommand per job,
// each registered from its own cli_<name>.cpp (cli.hpp).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <climits>
#include <string>

#include "cli.hpp"
#include "halemu/emu/app/run.hpp"

namespace {

std::string SelfPath(const char* argv0) {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n > 0) {
    buf[n] = '\0';
    return buf;
  }
  return argv0;
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = halemu::emu::cli;
  cli::CliContext ctx;
  ctx.self_path = SelfPath(argv[0]);

  CLI::App app{"halemu: hardware-in-the-loop emulator for the HAL suit's firmware"};
  app.set_version_flag("--version", halemu::emu::HalemuVersion());
  app.require_subcommand(1);
  cli::AddRunCommand(app, ctx);
  cli::AddCompareCommand(app, ctx);
  cli::AddViewCommand(app, ctx);
  cli::AddBenchCommand(app, ctx);
  cli::AddCampaignCommand(app, ctx);
  cli::AddExportCommand(app, ctx);
  cli::AddPopulationCommand(app, ctx);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help / --version: 0; bad arguments: 2 (bad input)
    const int code = app.exit(e);
    return code == 0 ? 0 : halemu::emu::kExitBadInput;
  }
  return ctx.exit_code;
}
