// URDF -> ChainDescription with urdfdom (Debian's liburdfdom), the ROS URDF parser.
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <set>

#include <Eigen/Geometry>
#include <urdf_parser/urdf_parser.h>

#include "fj/sim/robots/chain_description.hpp"
#include "fj/sim/robots/physical_consistency.hpp"

namespace fj::sim {
namespace {

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Pose then(const Pose& o) const { return {R * o.R, p + R * o.p}; }
};

Pose to_pose(const urdf::Pose& u) {
  Pose out;
  double x, y, z, w;
  u.rotation.getQuaternion(x, y, z, w);
  out.R = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  out.p = Eigen::Vector3d(u.position.x, u.position.y, u.position.z);
  return out;
}

// The ten parameters of an inertial given in a frame at `in_body` relative to the body frame.
// An inconsistent inertial (physical_consistency.hpp) throws, or with `warnings` is appended there.
Vec<double, spatial::kBodyParams> body_params(const urdf::Inertial& in, const Pose& in_body,
                                              const std::string& where, std::vector<std::string>* warnings) {
  const Pose com = in_body.then(to_pose(in.origin));
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!std::isfinite(in.mass) || !I.allFinite())
    throw std::runtime_error(where + ": inertial mass or inertia is not finite");
  if (const auto v = inertial_violation(in.mass, I)) {
    if (warnings == nullptr)
      throw std::runtime_error(where + ": physically inconsistent inertial: " + *v +
                               " (--allow-inconsistent loads it anyway, to inspect)");
    warnings->push_back(where + ": " + *v);
  }
  SerialChain<double, 1> one;  // reuse the model's own conversion
  one.set_link_inertial(0, in.mass, com.p, com.R * I * com.R.transpose());
  return one.link_params(0);
}

class Walker {
 public:
  Walker(const urdf::ModelInterface& model, ChainDescription& out, bool allow_inconsistent)
      : model_(model), out_(out), allow_inconsistent_(allow_inconsistent) {}

  // Visits `link`, whose frame is `in_body` in the frame of moving body `body` (-1: the base).
  void visit(const urdf::Link& link, int body, const Pose& in_body) {
    if (!visited_.insert(link.name).second)
      throw std::runtime_error("link '" + link.name + "' is reached twice (a kinematic loop); not a serial chain");
    if (link.inertial) {
      // The base's inertial is checked too (it is ignored, but a CAD export's error shows there).
      const Vec<double, spatial::kBodyParams> p =
          body_params(*link.inertial, in_body, "link '" + link.name + "'", allow_inconsistent_ ? &out_.warnings : nullptr);
      if (body >= 0) out_.link_params[static_cast<std::size_t>(body)] += p;
    }
    for (const auto& joint : link.child_joints) {
      if (joint->child_link_name == joint->parent_link_name)
        throw std::runtime_error("joint '" + joint->name + "': its parent and child are the same link '" +
                                 joint->child_link_name + "'");
      const urdf::Link* child = model_.getLink(joint->child_link_name).get();
      if (child == nullptr) throw std::runtime_error("joint '" + joint->name + "': child link missing");
      const Pose origin = in_body.then(to_pose(joint->parent_to_joint_origin_transform));
      switch (joint->type) {
        case urdf::Joint::FIXED:
          visit(*child, body, origin);
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
        case urdf::Joint::PRISMATIC: {
          if (body != out_.dof() - 1)
            throw std::runtime_error("joint '" + joint->name +
                                     "': a second moving joint below the same link; not a serial chain");
          if (out_.dof() == 7) throw std::runtime_error("joint '" + joint->name + "': more than 7 moving joints");
          ChainJoint<double> j;
          j.kind = joint->type == urdf::Joint::PRISMATIC ? JointKind::kPrismatic : JointKind::kRevolute;
          j.origin_R = origin.R;
          j.origin_p_m = origin.p;
          const Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
          if (!(axis.norm() > 1e-9) || !axis.allFinite())
            throw std::runtime_error("joint '" + joint->name + "': axis is zero or not finite");
          j.axis = axis.normalized();
          out_.joints.push_back(j);
          out_.joint_names.push_back(joint->name);
          out_.link_names.push_back(child->name);
          out_.link_params.push_back(Vec<double, spatial::kBodyParams>::Zero());
          out_.effort_limit_Nm.push_back(joint->limits ? joint->limits->effort : 0.0);
          out_.velocity_limit_rad_s.push_back(joint->limits ? joint->limits->velocity : 0.0);
          constexpr double kInf = std::numeric_limits<double>::infinity();
          const bool bounded = joint->type != urdf::Joint::CONTINUOUS && joint->limits &&
                               joint->limits->lower < joint->limits->upper;
          out_.position_lower_rad.push_back(bounded ? joint->limits->lower : -kInf);
          out_.position_upper_rad.push_back(bounded ? joint->limits->upper : kInf);
          visit(*child, out_.dof() - 1, Pose{});
          break;
        }
        case urdf::Joint::FLOATING:
        case urdf::Joint::PLANAR:
        default:
          throw std::runtime_error("joint '" + joint->name +
                                   "': only revolute, continuous, prismatic and fixed joints are supported");
      }
    }
  }

 private:
  const urdf::ModelInterface& model_;
  ChainDescription& out_;
  bool allow_inconsistent_;
  std::set<std::string> visited_;
};

// urdfdom's tree holds shared_ptrs both ways: a link owns its child links and joints, and a
// joint whose parent is its child puts a link among its own child links, a cycle that never
// frees (LeakSanitizer: 600 bytes per such file). Clearing every link's child lists and parent
// joint when the model is dropped breaks every cycle.
struct CycleBreaker {
  urdf::ModelInterfaceSharedPtr model;
  ~CycleBreaker() {
    if (!model) return;
    for (auto& entry : model->links_) {
      if (!entry.second) continue;
      entry.second->child_links.clear();
      entry.second->child_joints.clear();
      entry.second->parent_joint.reset();
    }
  }
};

}  // namespace

ChainDescription load_urdf_chain(const std::string& path, const UrdfLoadOptions& options) {
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(path + ": no such file");
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path);
  const CycleBreaker release{model};
  if (!model || !model->getRoot()) throw std::runtime_error(path + ": not a valid URDF (urdfdom rejected it)");
  ChainDescription d;
  d.name = model->getName();
  d.source = path;
  try {
    Walker(*model, d, options.allow_inconsistent).visit(*model->getRoot(), -1, Pose{});
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  if (d.dof() == 0) throw std::runtime_error(path + ": no moving joint");
  for (int i = 0; i < d.dof(); ++i) {
    if (!(d.link_params[static_cast<std::size_t>(i)](0) > 0.0))
      throw std::runtime_error(path + ": link '" + d.link_names[static_cast<std::size_t>(i)] + "' (moved by joint '" +
                               d.joint_names[static_cast<std::size_t>(i)] + "') has no mass");
  }
  return d;
}

}  // namespace fj::sim
