# Baseline controllers (rigid computed torque, Tomei's motor PD, Spong's singular
# perturbation, exact feedback linearisation) and the laws with proofs (passivity-based,
# torque feedback): unit tests and short closed-loop runs.
fj_add_test(fj_baselines closed_loop SOURCES
  baseline_config_test.cpp
  feedback_linearization_test.cpp
  motor_pd_gravity_test.cpp
  singular_perturbation_test.cpp
  passivity_based_test.cpp
  torque_feedback_test.cpp
  adaptive_passivity_test.cpp
  rigid_computed_torque_test.cpp
  float_double_agreement_test.cpp
  LIBS fj_sim)
