#include <algorithm>

#include "dynamics/lanes.hpp"

namespace simplan::detail {

std::vector<LaneSlotModel> laneSchedule(const Model& model) {
  const int nb = model.nbody();
  std::vector<int> nchild(nb, 0);
  for (int b = 1; b < nb; ++b) ++nchild[model.bodies[b].parent];
  // Chains, tip first: a tip is a leaf or a body with several children; a chain climbs from it while
  // the parent has no other child (the root always ends a chain). Children have larger indices than
  // their parents, so the chains come out after every chain that feeds their tip.
  std::vector<std::vector<int>> chains;
  std::vector<int> chain_of_tip(nb, -1);
  for (int tip = nb - 1; tip > 0; --tip) {
    if (nchild[tip] == 1) continue;
    std::vector<int> chain{tip};
    while (model.bodies[chain.back()].parent > 0 && nchild[model.bodies[chain.back()].parent] == 1)
      chain.push_back(model.bodies[chain.back()].parent);
    chain_of_tip[tip] = static_cast<int>(chains.size());
    chains.push_back(std::move(chain));
  }
  // List scheduling: each chain, in that order, takes the lane where it can start soonest, after the
  // last slot of every chain that feeds its tip (their tops pass it their inertias).
  const int nc = static_cast<int>(chains.size());
  std::vector<int> start(nc), lane_of_chain(nc), ready(nc, 0);
  int lane_free[kLanes] = {};
  int nslot = 0;
  for (int ch = 0; ch < nc; ++ch) {
    int best = 0;
    for (int l = 1; l < kLanes; ++l)
      if (std::max(lane_free[l], ready[ch]) < std::max(lane_free[best], ready[ch])) best = l;
    start[ch] = std::max(lane_free[best], ready[ch]);
    lane_of_chain[ch] = best;
    const int end = start[ch] + static_cast<int>(chains[ch].size());
    lane_free[best] = end;
    nslot = std::max(nslot, end);
    const int top_parent = model.bodies[chains[ch].back()].parent;
    if (top_parent > 0) ready[chain_of_tip[top_parent]] = std::max(ready[chain_of_tip[top_parent]], end);
  }

  std::vector<LaneSlotModel> slots(nslot);
  std::vector<int> slot_of(nb, -1), lane_of(nb, -1);
  for (LaneSlotModel& sm : slots) {
    for (int l = 0; l < kLanes; ++l) sm.body[l] = -1, sm.out_slot[l] = sm.out_lane[l] = -2;
  }
  for (int ch = 0; ch < nc; ++ch) {
    const int l = lane_of_chain[ch], n = static_cast<int>(chains[ch].size());
    for (int k = 0; k < n; ++k) {
      LaneSlotModel& sm = slots[start[ch] + k];
      sm.body[l] = chains[ch][k];
      sm.active[l] = 1;
      sm.cont[l] = k + 1 < n ? 1.0 : 0.0;
      sm.any_cont |= k + 1 < n;
      slot_of[chains[ch][k]] = start[ch] + k, lane_of[chains[ch][k]] = l;
    }
  }
  for (LaneSlotModel& sm : slots) {
    int any = 0;
    while (any + 1 < kLanes && sm.body[any] < 0) ++any;  // every slot holds a chain (see above)
    for (int l = 0; l < kLanes; ++l) {
      if (sm.body[l] < 0) sm.body[l] = sm.body[any];  // idle: a copy of an active lane's body
      const Body& body = model.bodies[sm.body[l]];
      const Joint& jt = model.joints[body.joint];
      sm.joint[l] = body.joint;
      sm.q_index[l] = jt.q_index;
      sm.v_index[l] = jt.v_index;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) sm.jtree_R[3 * i + j][l] = body.jtree.R(i, j);
        sm.jtree_p[i][l] = body.jtree.p[i];
      }
      sm.mass[l] = body.mass;
      for (int i = 0; i < 3; ++i) sm.jcom[i][l] = body.jcom[i];
      const Mat3& J = body.jinertia;
      const double Jv[6] = {J(0, 0), J(0, 1), J(0, 2), J(1, 1), J(1, 2), J(2, 2)};
      for (int i = 0; i < 6; ++i) sm.jinertia[i][l] = Jv[i];
      // An idle lane gets a diagonal of at least 1, so that it stays finite even for a massless body.
      sm.armature[l] = jt.armature + (sm.active[l] ? 0.0 : 1.0);
      sm.revolute[l] = jt.type == JointType::Prismatic ? 0.0 : 1.0;
      if (sm.active[l] && sm.cont[l] == 0) {
        const int parent = body.parent;
        sm.out_slot[l] = parent == 0 ? -1 : slot_of[parent];
        sm.out_lane[l] = parent == 0 ? 0 : lane_of[parent];
        sm.any_out = true;
      }
    }
  }
  return slots;
}

}  // namespace simplan::detail
