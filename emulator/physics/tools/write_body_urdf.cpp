// SPDX-License-Identifier: MIT
// Prints the body URDF for a wearer: write_body_urdf [height_m mass_kg] > body.urdf
// Without arguments: the trial patient (worlds/body/trial-patient.urdf is this output).
// write_body_urdf --version: the version.
#include <cstdlib>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>

#include "halemu/emu/body.hpp"

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--version") == 0) {
    std::cout << HALEMU_VERSION << "\n";
    return 0;
  }
  try {
    halemu::emu::BodyParams params = halemu::emu::DefaultBodyParams();
    if (argc == 3) {
      params = halemu::emu::WearerBodyParams(std::stod(argv[1]), std::stod(argv[2]));
    } else if (argc != 1) {
      std::cerr << "usage: write_body_urdf [height_m mass_kg]\n";
      return 2;
    }
    std::cout << halemu::emu::BuildBodyUrdf(params);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "write_body_urdf: " << e.what() << "\n";
    return 1;
  }
}
