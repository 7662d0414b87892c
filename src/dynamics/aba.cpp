// Articulated-body algorithm in world-frame spatial coordinates (Featherstone 2008, ch. 7, with
// every quantity at the world origin). Articulated inertias then pass from child to parent by plain
// addition, which saves the 6x6 coordinate transform per body of the body-frame formulation.
//
// Gravity enters as a fictitious upward acceleration of the world, a_w = -[0; g]; the body
// accelerations keep that offset (true acceleration = acc - a_w).
//
// The bodies other than the root run four at a time in SIMD lanes (lanes.hpp), with the symmetric
// articulated inertias stored as lower triangles: on humanoid32 this took a call from 2.4-2.5 us to
// 1.4-1.5 us, measured side by side. Lanes whose parent sits elsewhere than the same lane of the
// next slot (a chain's top) pass their inertia on one lane at a time.
#include "dynamics/lanes.hpp"
#include "dynamics/tree_pass.hpp"

namespace simplan {

namespace detail {

namespace {

// x = A^-1 b for a symmetric positive definite 6x6 A (the root's articulated inertia), by Cholesky
// with every loop of fixed length: Eigen's LLT runs its unblocked kernel over dynamic blocks even at
// 6x6, a few percent of a whole simulation step.
Vec6 solveSpd6(const Mat6& A, const Vec6& b) {
  double L[6][6];  // lower triangle, L[i][j] for j <= i
  double inv_diag[6];
#pragma GCC unroll 6
  for (int j = 0; j < 6; ++j) {
    double d = A(j, j);
#pragma GCC unroll 6
    for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
    const double ljj = std::sqrt(d);
    inv_diag[j] = 1.0 / ljj;
    L[j][j] = ljj;
#pragma GCC unroll 6
    for (int i = j + 1; i < 6; ++i) {
      double s = A(i, j);
#pragma GCC unroll 6
      for (int k = 0; k < j; ++k) s -= L[i][k] * L[j][k];
      L[i][j] = s * inv_diag[j];
    }
  }
  Vec6 y;
#pragma GCC unroll 6
  for (int i = 0; i < 6; ++i) {
    double s = b[i];
#pragma GCC unroll 6
    for (int k = 0; k < i; ++k) s -= L[i][k] * y[k];
    y[i] = s * inv_diag[i];
  }
  Vec6 x;
#pragma GCC unroll 6
  for (int i = 5; i >= 0; --i) {
    double s = y[i];
#pragma GCC unroll 6
    for (int k = i + 1; k < 6; ++k) s -= L[k][i] * x[k];
    x[i] = s * inv_diag[i];
  }
  return x;
}

// y = A x for the symmetric A stored as its lower triangle.
inline void symMul(const Lane* A, const Lane* x, Lane* y) {
  y[0] = A[0] * x[0] + A[1] * x[1] + A[3] * x[2] + A[6] * x[3] + A[10] * x[4] + A[15] * x[5];
  y[1] = A[1] * x[0] + A[2] * x[1] + A[4] * x[2] + A[7] * x[3] + A[11] * x[4] + A[16] * x[5];
  y[2] = A[3] * x[0] + A[4] * x[1] + A[5] * x[2] + A[8] * x[3] + A[12] * x[4] + A[17] * x[5];
  y[3] = A[6] * x[0] + A[7] * x[1] + A[8] * x[2] + A[9] * x[3] + A[13] * x[4] + A[18] * x[5];
  y[4] = A[10] * x[0] + A[11] * x[1] + A[12] * x[2] + A[13] * x[3] + A[14] * x[4] + A[19] * x[5];
  y[5] = A[15] * x[0] + A[16] * x[1] + A[17] * x[2] + A[18] * x[3] + A[19] * x[4] + A[20] * x[5];
}

inline Lane dot6(const Lane* a, const Lane* b) {
  return (a[0] * b[0] + a[1] * b[1]) + (a[2] * b[2] + a[3] * b[3]) + (a[4] * b[4] + a[5] * b[5]);
}

// The lanes of one slot before the backward pass: the bodies' world inertias and bias forces
// (external forces and implicit dampers included), joint axes and velocity-product accelerations.
void initSlot(const LaneSlotModel& sm, LaneSlot& slot, const VecX& v, const std::vector<Vec6>* fext,
              const ImplicitBodyDamping* damping, const Vec6& a_w) {
  // Copies, which the stores below (through may_alias pointers) cannot touch.
  Lane R[9], p[3], vel[6], S[6];
  for (int e = 0; e < 9; ++e) R[e] = lane(slot.R[e]);
  for (int i = 0; i < 3; ++i) p[i] = lane(slot.p[i]);
  for (int i = 0; i < 6; ++i) vel[i] = lane(slot.vel[i]), S[i] = lane(slot.S[i]);
  Lane* bias = lanes(slot.pA);
  inertiaAndBias<Lane>(lane(sm.mass), lanes(sm.jcom), lanes(sm.jinertia), R, p, vel, lanes(slot.IA), bias);

  // c = vel x (S qd): the motion cross product.
  const int* vi = sm.v_index;
  const Lane qd{v[vi[0]], v[vi[1]], v[vi[2]], v[vi[3]]};
  Lane m[6];
  for (int i = 0; i < 6; ++i) m[i] = S[i] * qd;
  Lane* c = lanes(slot.c);
  c[0] = vel[1] * m[2] - vel[2] * m[1];
  c[1] = vel[2] * m[0] - vel[0] * m[2];
  c[2] = vel[0] * m[1] - vel[1] * m[0];
  c[3] = vel[1] * m[5] - vel[2] * m[4] + vel[4] * m[2] - vel[5] * m[1];
  c[4] = vel[2] * m[3] - vel[0] * m[5] + vel[5] * m[0] - vel[3] * m[2];
  c[5] = vel[0] * m[4] - vel[1] * m[3] + vel[3] * m[1] - vel[4] * m[0];
  if (fext) {
    const double* f[kLanes];
    for (int l = 0; l < kLanes; ++l) f[l] = (*fext)[sm.body[l]].data();
    for (int i = 0; i < 6; ++i) bias[i] -= Lane{f[0][i], f[1][i], f[2][i], f[3][i]};
  }
  if (damping) {
    // -dt C acc_true with acc_true = acc - a_w: dt C joins the inertia, dt C a_w the bias.
    for (int l = 0; l < kLanes; ++l) {
      const int b = sm.body[l];
      if (!sm.active[l] || !damping->active[b]) continue;
      const Mat6& C = damping->dtC[b];
#pragma GCC unroll 6
      for (int i = 0; i < 6; ++i)
#pragma GCC unroll 6
        for (int j = 0; j <= i; ++j) slot.IA[sym(i, j)][l] += C(i, j);
      Vec6 Ca = C.rightCols<3>() * a_w.tail<3>();  // C a_w: a_w has no angular part
      if (damping->force) Ca += damping->force[b];
      for (int i = 0; i < 6; ++i) slot.pA[i][l] -= Ca[i];
    }
  }
}

}  // namespace

const VecX& abaAfterKinematics(const Model& model, Data& data, const VecX& v, const VecX& tau,
                               const std::vector<Vec6>* fext, const double* extra_diag,
                               const ImplicitBodyDamping* damping) {
  Vec6 a_w = Vec6::Zero();
  a_w.tail<3>() = -model.gravity;
  const int nslot = static_cast<int>(data.lane_schedule.size());
  std::vector<LaneSlot>& slots = data.lane_slots;
  const std::vector<LaneSlotModel>& sched = data.lane_schedule;

  // The root, alone.
  {
    const Body& root = model.bodies[0];
    const Pose& X = data.oMj[0];
    double R[9], I[21];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R[3 * i + j] = X.R(i, j);
    const Mat3& J = root.jinertia;
    const double Jv[6] = {J(0, 0), J(0, 1), J(0, 2), J(1, 1), J(1, 2), J(2, 2)};
    inertiaAndBias<double>(root.mass, root.jcom.data(), Jv, R, X.p.data(), data.vel[0].data(), I, data.root_pA.data());
    Mat6& IA = data.root_IA;
#pragma GCC unroll 6
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j <= i; ++j) IA(i, j) = IA(j, i) = I[sym(i, j)];
    if (fext) data.root_pA -= (*fext)[0];
    if (damping && damping->active[0]) {
      data.root_IA += damping->dtC[0];
      data.root_pA.noalias() -= damping->dtC[0] * a_w;
      if (damping->force) data.root_pA -= damping->force[0];
    }
  }
  for (int s = 0; s < nslot; ++s) initSlot(sched[s], slots[s], v, fext, damping, a_w);

  for (int s = 0; s < nslot; ++s) {
    const LaneSlotModel& sm = sched[s];
    LaneSlot& slot = slots[s];
    const Lane* IA = lanes(slot.IA);
    const Lane* S = lanes(slot.S);
    const Lane* pA = lanes(slot.pA);
    const Lane* c = lanes(slot.c);
    Lane* U = lanes(slot.U);
    const int* vi = sm.v_index;
    const Lane tau_l{tau[vi[0]], tau[vi[1]], tau[vi[2]], tau[vi[3]]};
    const int* j = sm.joint;
    const Lane extra = extra_diag ? Lane{extra_diag[j[0]], extra_diag[j[1]], extra_diag[j[2]], extra_diag[j[3]]} : Lane{};
    symMul(IA, S, U);
    const Lane D = dot6(S, U) + lane(sm.armature) + extra;
    const Lane Dinv = splat(1.0) / D;
    const Lane u = tau_l - dot6(S, pA);
    lane(slot.Dinv) = Dinv;
    lane(slot.u) = u;
    // Ia = IA - U U^T / D; the parent gets Ia and pA + Ia c + U u / D, with Ia c expanded so that
    // Ia is never formed on its own.
    Lane pa[6];
    symMul(IA, c, pa);
    const Lane k = (u - dot6(U, c)) * Dinv;
    for (int i = 0; i < 6; ++i) pa[i] += pA[i] + U[i] * k;
    if (sm.any_cont) {
      // Where the chain goes on, the parent is the same lane of the next slot.
      const Lane cont = lane(sm.cont);
      Lane* P = lanes(slots[s + 1].IA);
      Lane* Pp = lanes(slots[s + 1].pA);
      const Lane cDinv = cont * Dinv;
#pragma GCC unroll 6
      for (int i = 0; i < 6; ++i) {
        const Lane cUD = cDinv * U[i];
#pragma GCC unroll 6
        for (int jj = 0; jj <= i; ++jj) P[sym(i, jj)] += cont * IA[sym(i, jj)] - cUD * U[jj];
      }
      for (int i = 0; i < 6; ++i) Pp[i] += cont * pa[i];
    }
    if (sm.any_out) {
      alignas(32) double pa_s[6][kLanes];
      for (int i = 0; i < 6; ++i) lane(pa_s[i]) = pa[i];
      for (int l = 0; l < kLanes; ++l) {
        const int to = sm.out_slot[l];
        if (to == -2) continue;
        // Lane l of Ia, read from the slot's arrays: extracting lanes from registers costs more.
        double Ia[21], Ul[6];
        const double dinv = slot.Dinv[l];
        double pa_l[6];
        for (int i = 0; i < 6; ++i) Ul[i] = slot.U[i][l], pa_l[i] = pa_s[i][l];
#pragma GCC unroll 6
        for (int i = 0; i < 6; ++i)
#pragma GCC unroll 6
          for (int jj = 0; jj <= i; ++jj) Ia[sym(i, jj)] = slot.IA[sym(i, jj)][l] - Ul[i] * dinv * Ul[jj];
        if (to == -1) {
          Mat6& P = data.root_IA;
#pragma GCC unroll 6
          for (int i = 0; i < 6; ++i)
#pragma GCC unroll 6
            for (int jj = 0; jj < 6; ++jj) P(i, jj) += Ia[sym(i, jj)];
          for (int i = 0; i < 6; ++i) data.root_pA[i] += pa_l[i];
        } else {
          LaneSlot& P = slots[to];
          const int pl = sm.out_lane[l];
          for (int e = 0; e < 21; ++e) P.IA[e][pl] += Ia[e];
          for (int i = 0; i < 6; ++i) P.pA[i][pl] += pa_l[i];
        }
      }
    }
  }

  if (model.floating_base) {
    // The free joint's axes are the columns of S0 (invertible): S0^T IA S0 qdd = tau_b - S0^T (pA + IA a_w)
    // gives y = a_w + S0 qdd = IA^-1 (S0^-T tau_b - pA), one symmetric 6x6 solve.
    const Mat3& R = data.oMj[0].R;
    const Vec3& p = data.oMj[0].p;
    Vec6 f;  // S0^-T tau_b: the root-frame wrench [force; moment] as a world spatial force
    f.tail<3>() = R * tau.head<3>();
    f.head<3>() = R * tau.segment<3>(3) + p.cross(f.tail<3>());
    const Vec6 y = solveSpd6(data.root_IA, f - data.root_pA);
    data.acc[0] = y;
    // qdd = S0^-1 (y - a_w): w = R^T ang, v = R^T (lin - p x ang).
    const Vec6 a = y - a_w;
    data.qdd.segment<3>(3) = R.transpose() * a.head<3>();
    data.qdd.head<3>() = R.transpose() * (a.tail<3>() - p.cross(a.head<3>()));
  } else {
    data.acc[0] = a_w;
  }

  for (int s = nslot - 1; s >= 0; --s) {
    const LaneSlotModel& sm = sched[s];
    LaneSlot& slot = slots[s];
    // The parents' accelerations: the next slot's, lane for lane, where the chain goes on; the
    // root's or another slot's lane at a chain's top.
    Lane a[6];
    const Lane* c = lanes(slot.c);
    if (sm.any_cont) {
      const Lane cont = lane(sm.cont);
      const Lane* an = lanes(slots[s + 1].acc);
      for (int i = 0; i < 6; ++i) a[i] = c[i] + cont * an[i];
    } else {
      for (int i = 0; i < 6; ++i) a[i] = c[i];
    }
    if (sm.any_out)
      for (int l = 0; l < kLanes; ++l) {
        const int from = sm.out_slot[l];
        if (from == -2) continue;
        for (int i = 0; i < 6; ++i) a[i][l] += from == -1 ? data.acc[0][i] : slots[from].acc[i][sm.out_lane[l]];
      }
    const Lane* U = lanes(slot.U);
    const Lane* S = lanes(slot.S);
    const Lane qdd = (lane(slot.u) - dot6(U, a)) * lane(slot.Dinv);
    Lane* acc = lanes(slot.acc);
    for (int i = 0; i < 6; ++i) acc[i] = a[i] + S[i] * qdd;
    for (int l = 0; l < kLanes; ++l)
      if (sm.active[l]) data.qdd[sm.v_index[l]] = qdd[l];
  }
  return data.qdd;
}

}  // namespace detail

const VecX& aba(const Model& model, Data& data, const VecX& q, const VecX& v, const VecX& tau,
                const std::vector<Vec6>* fext) {
  detail::velocityKinematics(model, data, q, v);
  return detail::abaAfterKinematics(model, data, v, tau, fext, nullptr);
}

}  // namespace simplan
