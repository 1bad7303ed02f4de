// Drive conversion: motor-side rev / rev/s / Nm <-> joint-side rad / rad/s / Nm via the gear.
#include <gtest/gtest.h>

#include <limits>
#include <numbers>

#include "fj/protocol/drive_conversion.hpp"
#include "fj/protocol/odrive_cansimple.hpp"

namespace fj::protocol {
namespace {

TEST(ProtocolDriveConversion, ValidationRefusesZeroAndNonFinite) {
  EXPECT_TRUE(DriveConversion<double>{}.validate().ok());
  EXPECT_TRUE((DriveConversion<double>{-50.0, 0.1}).validate().ok());  // reversed mounting
  EXPECT_EQ((DriveConversion<double>{0.0, 0.0}).validate().error, ConfigError::kZero);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ((DriveConversion<double>{nan, 0.0}).validate().error, ConfigError::kNonFinite);
  EXPECT_EQ((DriveConversion<double>{-inf, 0.0}).validate().error, ConfigError::kNonFinite);
  const auto bad_offset = DriveConversion<float>{10.0f, std::numeric_limits<float>::infinity()};
  EXPECT_EQ(bad_offset.validate().error, ConfigError::kNonFinite);
  EXPECT_STREQ(bad_offset.validate().field, "drive.joint_offset_rad");
}

TEST(ProtocolDriveConversion, GearRatioScalesAnglesDownAndTorqueUp) {
  const DriveConversion<double> c{10.0, 0.5};
  EXPECT_DOUBLE_EQ(c.joint_position_rad(10.0f), 2 * std::numbers::pi + 0.5);
  EXPECT_DOUBLE_EQ(c.joint_velocity_rad_s(-5.0f), -std::numbers::pi);
  EXPECT_FLOAT_EQ(c.motor_torque_Nm(3.0), 0.3f);  // the motor supplies 1/N of the joint torque
  EXPECT_DOUBLE_EQ(c.joint_torque_Nm(0.25f), 2.5);
  const DriveConversion<double> reversed{-10.0, 0.0};
  EXPECT_DOUBLE_EQ(reversed.joint_position_rad(10.0f), -2 * std::numbers::pi);
  EXPECT_FLOAT_EQ(reversed.motor_torque_Nm(3.0), -0.3f);
}

TEST(ProtocolDriveConversion, InversesAgreeToFloatPrecision) {
  const DriveConversion<double> c{-7.5, 0.25};
  for (const double q : {-3.0, -0.1, 0.0, 1.0, 2.9}) {
    EXPECT_NEAR(c.joint_position_rad(c.motor_position_rev(q)), q, 1e-6);
    EXPECT_NEAR(c.joint_velocity_rad_s(c.motor_velocity_rev_s(q)), q, 1e-6);
    EXPECT_NEAR(c.joint_torque_Nm(c.motor_torque_Nm(q)), q, 1e-6);
  }
}

TEST(ProtocolDriveConversion, AbsurdTorqueBecomesInfinityAndIsNotSent) {
  const DriveConversion<double> c{1e-3, 0.0};
  const float motor_Nm = c.motor_torque_Nm(1e300);
  EXPECT_FALSE(odrive::encode_set_input_torque(0, motor_Nm).has_value());
}

}  // namespace
}  // namespace fj::protocol
