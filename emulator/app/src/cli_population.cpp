// SPDX-License-Identifier: MIT
// `halemu population FILE --n N [--seed S] [--jobs J] [--out DIR]`: a population of wearers
// (docs/patient.md, "A population").
#include <memory>
#include <string>

#include "cli.hpp"
#include "halemu/emu/app/population.hpp"

namespace halemu::emu::cli {

void AddPopulationCommand(CLI::App& app, CliContext& ctx) {
  struct Args {
    PopulationOptions opt;
    bool no_progress = false;
  };
  auto args = std::make_shared<Args>();
  PopulationOptions& opt = args->opt;
  CLI::App* c = app.add_subcommand(
      "population", "sample N wearers from a population file, fit, run and report each");
  c->add_option("population", opt.path, "population file (worlds/populations/*.yaml)")->required();
  c->add_option("--n", opt.n, "wearers to sample")->check(CLI::Range(1, 100000))->capture_default_str();
  c->add_option("--seed", opt.seed, "sampling seed (and every run's seed)")->capture_default_str();
  c->add_option("--jobs,-j", opt.jobs, "runs in parallel")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  c->add_option("--out", opt.out_dir, "output folder (default populations/<name>)");
  c->add_option("--firmware", opt.firmware_path,
                 "hal-firmware executable for every run (default: halemu run's, $HALEMU_FIRMWARE "
                 "else the build tree's)");
  c->add_flag("--no-progress", args->no_progress, "no progress lines on stderr");
  c->callback([args, &ctx] {
    PopulationOptions o = args->opt;
    o.self_path = ctx.self_path;
    o.progress = !args->no_progress;
    ctx.exit_code = RunPopulation(o);
  });
}

}  // namespace halemu::emu::cli
