// The robot's geometry (MODEL.md "Geometry"): body frame, the two cylinders' axes, centres,
// orientations and legs in the world, and the physical quantities behind the model's checks
// (angular momentum, kinetic energy). Used by the 3D view and by the tests.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "felis/model.hpp"

namespace felis {

// The uniform cylinders behind Table I: mass m = 1, joint-to-centre distance l = 2 (length 4),
// radius 1; I1, ν, λ then follow (λ = m l² / I1).
struct BodyDimensions {
  double mass = 1.0;         // m [kg]
  double half_length = 2.0;  // l [m], from the joint O to a body's centre
  double radius = 1.0;       // [m]
};

// Rotation about a unit axis by angle [rad].
Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& axis, double angle);

// R(χ) = Rot(e2, χ2) · Rot(e3, χ3) · Rot(e1, χ1): body-frame vectors to the world.
Eigen::Matrix3d body_frame_rotation(double chi1, double chi2, double chi3);

// Pose of one cylinder in the world, centroid at the origin.
struct BodyPose {
  Eigen::Vector3d centre;    // world position of the body's centre [m]
  Eigen::Vector3d axis;      // unit symmetry axis d_i in the world (from O outwards along the body)
  Eigen::Matrix3d rotation;  // body-fixed frame → world: columns (legs, axis × legs, axis)
  Eigen::Vector3d legs;      // unit direction of the body's legs in the world
};

struct RobotPose {
  Eigen::Vector3d joint;           // O in the world
  std::array<BodyPose, 2> bodies;  // front (B1), rear (B2)
  Eigen::Matrix3d frame;           // R(χ)
};

// The pose for a state, with l from the dimensions. ψ, θ1, θ2 and χ1..χ3 are read from x.
RobotPose robot_pose(const State& x, double half_length);

// The shape metric g = diag(g11, g22, g33) of MODEL.md in (ψ, φ1, φ2).
Eigen::Vector3d shape_metric(const ModelParams& p, double bend);

// ½ (g11 ψ̇² + g22 φ̇1² + g33 φ̇2²).
double kinetic_energy_from_metric(const ModelParams& p, const State& x);

// Body angular velocity Ω of the frame (Rᵀ Ṙ = [Ω]×), from the model: (0, −ν s φ̇1/A, −ν c φ̇2/B).
Eigen::Vector3d frame_angular_velocity(const ModelParams& p, const State& x);

// The momentum and energy of the two rigid bodies computed directly from the geometry, with the
// frame turning at omega_frame (body coordinates) and the shape moving at the state's rates.
// With omega_frame = frame_angular_velocity the momentum is zero (check 1 of MODEL.md); the energy
// equals kinetic_energy_from_metric (check 2). Both are returned in body-frame coordinates.
struct RigidBodyQuantities {
  Eigen::Vector3d angular_momentum;
  double kinetic_energy;
};
RigidBodyQuantities rigid_body_quantities(const ModelParams& p, const BodyDimensions& dims,
                                          const State& x, const Eigen::Vector3d& omega_frame);

// Dimensions consistent with a model: l from m and λ I1 = m l².
BodyDimensions dimensions_for(const ModelParams& p, double mass = 1.0, double radius = 1.0);

}  // namespace felis
