#pragma once
// Where a posture comes to rest: a posture placed on the ground and held under PD for a while, the
// root's resting pose and where the feet touch. The bundled problems' goals were derived from it by
// hand (the new posture's feet under the middle of the old one's); goalUnderStart() does the same
// arithmetic, for `simplan settle --goal-for` and for a problem's `goal.root.relative_to_start`.
#include <string>
#include <vector>

#include "simplan/model.hpp"
#include "simplan/simulator.hpp"

namespace simplan {

// The root speed [m/s] below which a held posture counts as at rest: `settle`, `init-robot` and a
// problem's goal.root.relative_to_start all judge by it.
constexpr double kRestSpeed = 0.01;

struct RestingPose {
  Pose root;           // world
  double speed = 0;    // the root's speed when the hold ends [m/s]
  int touching = 0;    // contact vertices touching a surface
  struct Foot {
    std::string name;
    Vec3 at = Vec3::Zero();            // the foot frame's origin, world
    double lo = INFINITY, hi = -INFINITY;  // touching span ahead of the root along its heading; inf: none
    bool touches() const { return lo <= hi; }
  };
  std::vector<Foot> feet;  // the overlay's left and right foot, where it names them
  bool atRest() const { return speed <= kRestSpeed; }
  Vec3 heading() const;    // the root's x axis in the ground plane
  // The middle of where the feet touch, ahead of the root along its heading; NaN when none touches.
  double supportMiddle() const;
};

// `joints` placed on the ground (root pitched by `pitch`, turned by `yaw` about the vertical), then
// held for `seconds` in `env` under `options`.
RestingPose settlePosture(const Model& model, const Environment& env, const SimOptions& options, const VecX& joints,
                          double pitch, double yaw, double seconds);

// Where the root of `goal` rests when its feet's touching span has its middle under the middle of
// `start`'s, along start's heading: goal's own height, roll and pitch, start's heading turned by
// `yaw`, then moved `forward` and `left` in start's heading frame. Throws when a foot span is missing.
struct GoalOffset {
  double forward = 0, left = 0, yaw = 0;  // [m], [m], [rad] counter-clockwise seen from above
  bool under_support = true;              // false: the root's vertical line stays where start's is
};
Pose goalUnderStart(const RestingPose& start, const RestingPose& goal, const GoalOffset& offset);

}  // namespace simplan
