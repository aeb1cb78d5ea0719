// SPDX-License-Identifier: MIT
// fit_firmware: prints the firmware body model fitted to the trial patient, the contents of
// worlds/firmware/trial-patient.yaml (tests check the committed file against it):
//   build/tests/integration/fit_firmware > worlds/firmware/trial-patient.yaml
#include <cstdio>

#include "halemu/emu/body.hpp"
#include "halemu/emu/firmware_fit.hpp"

int main() {
  using namespace halemu::emu;
  const BodyModel body = LoadBodyModel(BuildBodyUrdf(DefaultBodyParams()), "trial patient");
  FitResidual r;
  const auto fit = FitFirmwareModel(body, &r);
  std::fputs(FittedParamsYaml(fit, "the trial patient (160 cm, 68 kg, default HAL suit)").c_str(),
             stdout);
  std::fprintf(stderr, "largest CoM offset from its segment axis: %.4f m (%s)\n",
               r.max_off_axis_m, r.worst_segment.c_str());
  return 0;
}
