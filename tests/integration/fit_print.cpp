#include <cstdio>
#include "halemu/emu/firmware_fit.hpp"
#include "halemu/emu/body.hpp"
int main(){ using namespace halemu::emu;
 auto b = LoadBodyModel(BuildBodyUrdf(DefaultBodyParams()),"default");
 FitResidual r; auto f = FitFirmwareModel(b,&r);
 std::fputs(FittedParamsYaml(f,"trial patient").c_str(),stdout);
 std::printf("off axis %.4f %s\n", r.max_off_axis_m, r.worst_segment.c_str());
 for (auto& l: b.links) std::printf("%s m %.3f com %.3f %.3f %.3f\n", l.name.c_str(), l.mass_kg, l.com_m.x(), l.com_m.y(), l.com_m.z());
}
