# Firmware body model fitted to the trial patient (160 cm, 68 kg, default HAL suit) (halemu::emu::FitFirmwareModel): segment masses with the suit parts
# lumped on them, CoM distances along each segment, lengths.
shank_mass_kg: 4.9444
shank_com_m: 0.2572
shank_length_m: 0.3936
thigh_mass_kg: 12.1288
thigh_com_m: 0.2484
thigh_length_m: 0.3920
hat_mass_kg: 45.4904
hat_com_m: 0.2561
suit_shank_mass_kg: 0.0000
suit_thigh_mass_kg: 0.0000
suit_waist_mass_kg: 0.0000
total_mass_kg: 83.9000
