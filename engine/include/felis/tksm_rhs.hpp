// The TKSM state equation (paper eq. 5 completed by MODEL.md) as a template over the scalar type:
// double, forward-mode AD scalars, and SIMD vectors of doubles (several candidates at once). Kept
// free of Eigen and the standard streams so that ISA-specific translation units can include it.
#pragma once

#include <array>
#include <cmath>

namespace felis {

inline constexpr int kStateDim = 9;
inline constexpr int kInputDim = 3;
inline constexpr double kPi = 3.14159265358979323846;

// Sine and cosine of a double, the same bits on every x86-64 and in every SIMD width: SLEEF's
// deterministic ("cinz", no FMA) functions, accurate to 3.5 ulp. The model uses these instead of
// libm so a candidate's cost never depends on how many candidates were evaluated side by side.
void deterministic_sincos(double x, double* sin_out, double* cos_out);

// How tksm_rhs takes sin and cos of its scalar type; specialised for double and SIMD vectors.
template <typename T>
struct ScalarOps {
  static void sincos(const T& x, T* s, T* c) {
    using std::cos;
    using std::sin;
    *s = sin(x);
    *c = cos(x);
  }
};
template <>
struct ScalarOps<double> {
  static void sincos(double x, double* s, double* c) { deterministic_sincos(x, s, c); }
};

// Indices into the state x = [ψ, θ1, θ2, χ1, χ2, χ3, ψ̇, φ̇1, φ̇2] (MODEL.md "Parameters and state").
enum StateIndex : int {
  kBend = 0,           // ψ, bending angle between the two bodies [rad], 0 < ψ < π
  kTwistFront = 1,     // θ1, twist of the front body about d1 [rad]
  kTwistRear = 2,      // θ2, twist of the rear body about −d2 [rad]
  kEuler1 = 3,         // χ1, rotation about e1 (innermost factor of R(χ)) [rad]
  kEuler2 = 4,         // χ2, rotation about the spine e2 (the righting half turn) [rad]
  kEuler3 = 5,         // χ3, rotation about e3, |χ3| < π/2 [rad]
  kBendRate = 6,       // ψ̇ [rad/s]
  kMeanTwistRate = 7,  // φ̇1 = (θ̇1 + θ̇2)/2 [rad/s]
  kDiffTwistRate = 8,  // φ̇2 = (θ̇1 − θ̇2)/2 [rad/s]
};

// Short names of the nine states and three inputs, for CSV headers, JSON and plots.
inline constexpr std::array<const char*, kStateDim> kStateNames = {
    "psi", "theta1", "theta2", "chi1", "chi2", "chi3", "psi_dot", "phi1_dot", "phi2_dot"};
inline constexpr std::array<const char*, kInputDim> kInputNames = {"u1", "u2", "u3"};

// Model parameters (paper Sec. V.A, from Iwai et al.). All must be finite and positive.
struct ModelParams {
  double inertia = 1.5833;        // I1, transverse moment of inertia of one body [kg·m²]
  double inertia_ratio = 0.3158;  // ν = I3 / I1, axial over transverse inertia [-]
  double mass_ratio = 2.5263;     // λ = m l² / I1 [-]

  bool operator==(const ModelParams&) const = default;
};

// ẋ = f(x, u): the TKSM state equation of MODEL.md. Templated on the scalar so the same code runs
// in double and under forward-mode automatic differentiation. x has 9 entries, u 3, dx 9.
// Valid inside the domain 0 < ψ < π, |χ3| < π/2; outside it the result may be infinite or NaN.
template <typename T>
inline void tksm_rhs(const ModelParams& p, const T* x, const T* u, T* dx) {
  const double nu = p.inertia_ratio;
  const double lambda = p.mass_ratio;
  const double i1 = p.inertia;

  const T half_bend = x[kBend] * 0.5;
  T s, c;
  ScalarOps<T>::sincos(half_bend, &s, &c);
  const T s2 = s * s;
  const T c2 = c * c;
  const T a = c2 + nu * s2;                   // A
  const T b = (1.0 + lambda) * s2 + nu * c2;  // B

  T sin_chi1, cos_chi1, sin_chi3, cos_chi3;
  ScalarOps<T>::sincos(x[kEuler1], &sin_chi1, &cos_chi1);
  ScalarOps<T>::sincos(x[kEuler3], &sin_chi3, &cos_chi3);

  const T bend_rate = x[kBendRate];
  const T phi1_dot = x[kMeanTwistRate];
  const T phi2_dot = x[kDiffTwistRate];

  const T front = s * phi1_dot / a;                  // s φ̇1 / A
  const T rear = c * phi2_dot / b;                   // c φ̇2 / B
  const T mix = front * cos_chi1 - rear * sin_chi1;  // the bracket "a" of MODEL.md

  const T one_plus_lc2 = 1.0 + lambda * c2;
  const T f1 = nu * (sin_chi3 / cos_chi3) * mix;
  const T f2 = -nu * mix / cos_chi3;
  const T f3 = -nu * (front * sin_chi1 + rear * cos_chi1);
  const T f4 = 2.0 * s * c / one_plus_lc2 *
               (lambda / 4.0 * bend_rate * bend_rate - nu * nu / (a * a) * phi1_dot * phi1_dot +
                (1.0 + lambda) * nu * nu / (b * b) * phi2_dot * phi2_dot);
  const T f5 = nu * s / (a * c) * bend_rate * phi1_dot;
  const T f6 = -nu * c / (b * s) * bend_rate * phi2_dot;
  const T f7 = 2.0 / (i1 * one_plus_lc2);
  const T f8 = a / (2.0 * nu * i1 * c2);
  const T f9 = b / (2.0 * nu * i1 * (1.0 + lambda) * s2);

  dx[kBend] = bend_rate;
  dx[kTwistFront] = phi1_dot + phi2_dot;
  dx[kTwistRear] = phi1_dot - phi2_dot;
  dx[kEuler1] = f1;
  dx[kEuler2] = f2;
  dx[kEuler3] = f3;
  dx[kBendRate] = f4 + f7 * u[0];
  dx[kMeanTwistRate] = f5 + f8 * (u[1] + u[2]);
  dx[kDiffTwistRate] = f6 + f9 * (u[1] - u[2]);
}

}  // namespace felis
