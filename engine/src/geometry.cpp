// Geometry of the two-cylinder robot (MODEL.md "Geometry") and the rigid-body quantities behind
// the model's checks.
#include "felis/geometry.hpp"

#include <cmath>

namespace felis {

Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

Eigen::Matrix3d body_frame_rotation(double chi1, double chi2, double chi3) {
  return axis_rotation(Eigen::Vector3d::UnitY(), chi2) *
         axis_rotation(Eigen::Vector3d::UnitZ(), chi3) *
         axis_rotation(Eigen::Vector3d::UnitX(), chi1);
}

namespace {

struct BodyFrameShape {
  Eigen::Vector3d joint;     // O, with the centroid at the origin
  Eigen::Vector3d axis[2];   // d1, d2
  Eigen::Vector3d legs0[2];  // legs at zero twist
};

// e1 = x, e2 = y (spine), e3 = z (bisector of the bend); l is the joint-to-centre distance.
BodyFrameShape shape_in_body_frame(double bend, double half_length) {
  const double s = std::sin(bend / 2);
  const double c = std::cos(bend / 2);
  BodyFrameShape shape;
  shape.joint = Eigen::Vector3d(0, 0, -half_length * c);
  shape.axis[0] = Eigen::Vector3d(0, s, c);
  shape.axis[1] = Eigen::Vector3d(0, -s, c);
  // normalize(e3 − (e3·d_i) d_i): the component of "up" perpendicular to each body.
  shape.legs0[0] = Eigen::Vector3d(0, -c, s);
  shape.legs0[1] = Eigen::Vector3d(0, c, s);
  return shape;
}

}  // namespace

RobotPose robot_pose(const State& x, double half_length) {
  const Eigen::Matrix3d frame = body_frame_rotation(x[kEuler1], x[kEuler2], x[kEuler3]);
  const BodyFrameShape shape = shape_in_body_frame(x[kBend], half_length);
  // Body 1 turns by θ1 about +d1, body 2 by θ2 about −d2 (the paper's OX2, tail → O).
  const double twist[2] = {x[kTwistFront], -x[kTwistRear]};
  RobotPose pose;
  pose.frame = frame;
  pose.joint = frame * shape.joint;
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d d = shape.axis[i];
    const Eigen::Vector3d legs = axis_rotation(d, twist[i]) * shape.legs0[i];
    BodyPose& body = pose.bodies[i];
    body.axis = frame * d;
    body.legs = frame * legs;
    body.centre = frame * (shape.joint + half_length * d);
    body.rotation.col(0) = body.legs;
    body.rotation.col(1) = body.axis.cross(body.legs);
    body.rotation.col(2) = body.axis;
  }
  return pose;
}

Eigen::Vector3d shape_metric(const ModelParams& p, double bend) {
  const double s = std::sin(bend / 2);
  const double c = std::cos(bend / 2);
  const double nu = p.inertia_ratio;
  const double lambda = p.mass_ratio;
  const double a = c * c + nu * s * s;
  const double b = (1 + lambda) * s * s + nu * c * c;
  return {p.inertia * (1 + lambda * c * c) / 2, 2 * nu * p.inertia * c * c / a,
          2 * nu * p.inertia * (1 + lambda) * s * s / b};
}

double kinetic_energy_from_metric(const ModelParams& p, const State& x) {
  const Eigen::Vector3d g = shape_metric(p, x[kBend]);
  return 0.5 * (g[0] * x[kBendRate] * x[kBendRate] + g[1] * x[kMeanTwistRate] * x[kMeanTwistRate] +
                g[2] * x[kDiffTwistRate] * x[kDiffTwistRate]);
}

Eigen::Vector3d frame_angular_velocity(const ModelParams& p, const State& x) {
  const double s = std::sin(x[kBend] / 2);
  const double c = std::cos(x[kBend] / 2);
  const double nu = p.inertia_ratio;
  const double a = c * c + nu * s * s;
  const double b = (1 + p.mass_ratio) * s * s + nu * c * c;
  return {0.0, -nu * s * x[kMeanTwistRate] / a, -nu * c * x[kDiffTwistRate] / b};
}

BodyDimensions dimensions_for(const ModelParams& p, double mass, double radius) {
  return {mass, std::sqrt(p.mass_ratio * p.inertia / mass), radius};
}

RigidBodyQuantities rigid_body_quantities(const ModelParams& p, const BodyDimensions& dims,
                                          const State& x, const Eigen::Vector3d& omega_frame) {
  const double l = dims.half_length;
  const double s = std::sin(x[kBend] / 2);
  const double c = std::cos(x[kBend] / 2);
  const double bend_rate = x[kBendRate];
  const BodyFrameShape shape = shape_in_body_frame(x[kBend], l);
  const Eigen::Vector3d e1 = Eigen::Vector3d::UnitX();
  // Shape velocities in the body frame: Ȯ, ḋ_i, and each body's angular velocity relative to the
  // frame (the bend turns d1 about −e1 and d2 about +e1 at ψ̇/2; the twists spin about ±d_i).
  const Eigen::Vector3d joint_rate(0, 0, l * s * bend_rate / 2);
  const Eigen::Vector3d axis_rate[2] = {Eigen::Vector3d(0, c, -s) * (bend_rate / 2),
                                        Eigen::Vector3d(0, -c, -s) * (bend_rate / 2)};
  const double twist_rate_front = x[kMeanTwistRate] + x[kDiffTwistRate];  // θ̇1
  const double twist_rate_rear = x[kMeanTwistRate] - x[kDiffTwistRate];   // θ̇2
  const Eigen::Vector3d relative_spin[2] = {-bend_rate / 2 * e1 + twist_rate_front * shape.axis[0],
                                            bend_rate / 2 * e1 - twist_rate_rear * shape.axis[1]};

  RigidBodyQuantities q{Eigen::Vector3d::Zero(), 0.0};
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d& d = shape.axis[i];
    const Eigen::Vector3d centre = shape.joint + l * d;
    const Eigen::Vector3d velocity = omega_frame.cross(centre) + joint_rate + l * axis_rate[i];
    const Eigen::Vector3d omega = omega_frame + relative_spin[i];
    const Eigen::Matrix3d inertia =
        p.inertia * (Eigen::Matrix3d::Identity() - (1 - p.inertia_ratio) * d * d.transpose());
    q.angular_momentum += dims.mass * centre.cross(velocity) + inertia * omega;
    q.kinetic_energy += 0.5 * (dims.mass * velocity.squaredNorm() + omega.dot(inertia * omega));
  }
  return q;
}

}  // namespace felis
