#pragma once
// A serial arm read from a URDF, on the host: the joints (kinematics), each moving link's ten
// inertial parameters and the joint limits, with N known only at run time. `make_chain<N>`
// turns it into the fixed-size fj::SerialChain the controllers use; `with_chain` dispatches
// on the joint count (1..7) to a generic lambda.
//
// What a URDF may contain: one serial chain of revolute, continuous or prismatic joints from
// the root link; fixed joints anywhere (their links' inertia is merged into the moving link
// they hang from; a fixed frame with no inertial is allowed). Errors (file missing, not a URDF,
// a floating or planar joint, two moving joints below one link, a moving link without mass,
// more than 7 moving joints, a joint whose parent is its child, a kinematic loop) throw
// std::runtime_error with the offending element named. So does a link whose inertial is not
// physically consistent (physical_consistency.hpp: mass >= 0, inertia positive semidefinite,
// principal moments within the triangle inequality), unless UrdfLoadOptions::allow_inconsistent,
// which loads it and lists each violation in ChainDescription::warnings (for inspecting a CAD
// export; the tools' --allow-inconsistent).
#include <array>
#include <bit>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "fj/model/serial_chain.hpp"

namespace fj::sim {

struct ChainDescription {
  std::string name;                          // the URDF's robot name
  std::string source;                        // the file it came from
  std::vector<std::string> joint_names;      // moving joints, base to tip
  std::vector<std::string> link_names;       // the link each moves
  std::vector<ChainJoint<double>> joints;
  std::vector<Vec<double, spatial::kBodyParams>> link_params;  // fj/model/spatial.hpp layout
  std::vector<double> effort_limit_Nm;       // URDF <limit effort>, 0 when absent
  std::vector<double> velocity_limit_rad_s;  // URDF <limit velocity> (rad/s or m/s), 0 when absent
  // URDF <limit lower/upper> of revolute and prismatic joints; -inf/+inf for a continuous joint
  // or when absent (lower >= upper).
  std::vector<double> position_lower_rad, position_upper_rad;
  std::vector<std::string> warnings;         // inconsistent inertials loaded by allow_inconsistent
  spatial::Vec3<double> gravity_m_s2{0.0, 0.0, -9.81};  // URDF's convention: base z up

  int dof() const { return static_cast<int>(joints.size()); }
};

struct UrdfLoadOptions {
  bool allow_inconsistent = false;  // load physically inconsistent inertials, listed in warnings
};

ChainDescription load_urdf_chain(const std::string& path, const UrdfLoadOptions& options = {});

// The fixed-size model; motor inertia and stiffness are left at 1 (the scenario sets them).
template <int N>
SerialChain<double, N> make_chain(const ChainDescription& d) {
  if (d.dof() != N)
    throw std::runtime_error(d.source + ": has " + std::to_string(d.dof()) + " moving joints, expected " +
                             std::to_string(N));
  SerialChain<double, N> c;
  c.gravity_m_s2 = d.gravity_m_s2;
  for (int i = 0; i < N; ++i) {
    c.joints[static_cast<std::size_t>(i)] = d.joints[static_cast<std::size_t>(i)];
    c.link_params(i) = d.link_params[static_cast<std::size_t>(i)];
  }
  return c;
}

// The joint counts with_chain instantiates, as a bit mask (bit n: n joints). Every count 1..7
// by default; a build may narrow it (CMake's FJ_URDF_TOOL_DOFS; host-asan keeps 3 and 7, the
// shipped arms its tests load, since each count costs about 5 s of compile in fj-dynamics).
#ifndef FJ_WITH_CHAIN_DOFS_MASK
#define FJ_WITH_CHAIN_DOFS_MASK 0xFE
#endif

namespace detail {
template <int N, class R, class F>
R with_chain_from(const ChainDescription& d, F& f) {
  if constexpr (N > 7) {
    throw std::runtime_error(d.source + ": " + std::to_string(d.dof()) +
                             " moving joints; flexjoint's serial chains have 1 to 7");
  } else {
    if constexpr (((FJ_WITH_CHAIN_DOFS_MASK >> N) & 1) != 0) {
      if (d.dof() == N) return f(make_chain<N>(d));
    } else if (d.dof() == N) {
      throw std::runtime_error(d.source + ": " + std::to_string(N) +
                               " moving joints: this build's tools have no chains of that count "
                               "(CMake option FJ_URDF_TOOL_DOFS)");
    }
    return with_chain_from<N + 1, R>(d, f);
  }
}
}  // namespace detail

// f(chain) with chain a SerialChain<double, N> for N = d.dof() (f returns the same type for
// every N); throws std::runtime_error for a count outside 1..7 or one this build leaves out.
template <class F>
decltype(auto) with_chain(const ChainDescription& d, F&& f) {
  constexpr unsigned kMask = (FJ_WITH_CHAIN_DOFS_MASK) & 0xFEu;
  static_assert(kMask != 0, "FJ_WITH_CHAIN_DOFS_MASK names no joint count of 1..7");
  using R = std::invoke_result_t<F&, SerialChain<double, std::countr_zero(kMask)>>;
  return detail::with_chain_from<1, R>(d, f);
}

}  // namespace fj::sim
