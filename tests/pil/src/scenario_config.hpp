#pragma once
// The parameters of a paper scenario, as plain constants for an image that cannot parse YAML.
// Instances are generated at build time from host_sim/scenarios/*.yaml by
// tests/pil/gen_scenario_header.py (so they cannot drift from what fj-sim runs; the hardware defaults are the host's own,
// fj/sim/hardware_defaults.hpp). Values are the
// YAML's doubles; the image casts them to its controller scalar. Gain matrices are diagonal
// (the generator refuses anything else).
#include "fj/sim/firmware_path_config.hpp"

namespace fj::pil {

enum class ControllerKind { kNonadaptive, kAdaptive };

struct ScenarioConfig {
  const char* name;
  ControllerKind controller;
  double period_s;
  int plant_substeps;
  // Two-link planar arm (fj::TwoLinkPhysicalParams).
  double link_mass_kg[2];
  double link_length_m[2];
  double gravity_m_s2;
  double motor_inertia_kgm2[2];
  double stiffness_Nm_per_rad[2];
  // Sinusoid trajectory.
  double offset_rad[2];
  double amplitude_rad[2];
  double frequency_rad_s[2];
  double phase_rad[2];
  // Tracking gains (diagonals).
  double Lambda_l[2];
  double Lambda_m[2];
  double K_l[2];
  double K_m[2];
  double epsilon;
  double delta;
  double k0;
  bool k_integration_energy;
  // Adaptive law only (diagonals; zero-initialised for the nonadaptive scenario).
  double r;
  double Gamma_theta[5];
  double Gamma_J[2];
  double Gamma_K[2];
  double theta_hat0[5];
  double J_hat0[2];
  double K_hat0[2];
  // Initial plant state; qm_static: motors in static equilibrium K (qm - ql) = G(ql).
  double ql0_rad[2];
  double dql0_rad_s[2];
  bool qm0_static;
  double qm0_rad[2];
  double dqm0_rad_s[2];
  // The firmware path's hardware (CAN, drives, link encoders, loop options), as fj-sim reads it.
  fj::sim::HardwareParams<2> hardware;
  // hardware.cia402_boot_bus's file name, or null: the image then boots from the default tables.
  const char* cia402_boot_bus;
};

}  // namespace fj::pil
