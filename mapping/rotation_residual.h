// The small-angle difference of two unit quaternions (w first) as a
// three-vector residual, for Ceres cost functors that pull one rotation to
// another (rig, image pairs, priors).
#pragma once

#include <ceres/rotation.h>

namespace proca {

// r = w · 2 vec(q_ref^-1 q): about w times the angle (radians) of the
// rotation from q_ref to q, along its axis; the sign of q_ref^-1 q is fixed
// so that q and -q give the same residual.
template <typename T>
void RotationResidual(const T* q_ref, const T* q, double w, T* r) {
  const T inv[4] = {q_ref[0], -q_ref[1], -q_ref[2], -q_ref[3]};
  T e[4];
  ceres::QuaternionProduct(inv, q, e);
  const T sign = e[0] < T(0) ? T(-1) : T(1);
  for (int k = 0; k < 3; ++k) r[k] = T(2 * w) * sign * e[k + 1];
}

// q_b q_a^-1: the rotation from a's frame to b's.
template <typename T>
void RelativeRotation(const T* qa, const T* qb, T* out) {
  const T qa_inv[4] = {qa[0], -qa[1], -qa[2], -qa[3]};
  ceres::QuaternionProduct(qb, qa_inv, out);
}

}  // namespace proca
