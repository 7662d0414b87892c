#include "simplan/model.hpp"

#include <algorithm>
#include <cmath>

namespace simplan {

const char* toString(JointType t) {
  switch (t) {
    case JointType::Revolute: return "revolute";
    case JointType::Continuous: return "continuous";
    case JointType::Prismatic: return "prismatic";
  }
  return "?";
}

double Model::totalMass() const {
  double m = 0;
  for (const Body& b : bodies) m += b.mass;
  return m;
}

VecX Model::encoderOffsets() const {
  VecX o(nj());
  for (int j = 0; j < nj(); ++j) o[j] = joints[j].encoder_offset;
  return o;
}

int Model::jointIndex(const std::string& n) const {
  for (int j = 0; j < nj(); ++j)
    if (joints[j].name == n) return j;
  return -1;
}

int Model::frameIndex(const std::string& n) const {
  for (int f = 0; f < static_cast<int>(frames.size()); ++f)
    if (frames[f].name == n) return f;
  return -1;
}

int Model::bodyIndex(const std::string& n) const {
  for (int b = 0; b < nbody(); ++b)
    if (bodies[b].name == n) return b;
  return -1;
}

void Model::finalize() {
  for (Body& b : bodies) {
    b.jQ = b.parent < 0 ? Mat3::Identity()
                        : Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), b.axis).toRotationMatrix();
    b.jcom = b.jQ.transpose() * b.com;
    b.jinertia = b.jQ.transpose() * b.inertia * b.jQ;
    if (b.parent >= 0) {
      const Mat3& Qp = bodies[b.parent].jQ;
      b.jtree = Pose(Qp.transpose() * b.tree.R * b.jQ, Qp.transpose() * b.tree.p);
    }
    b.jbound_center = b.jQ.transpose() * b.bound.center;
  }
  for (VertexCluster& c : clusters) c.jcenter = bodies[vertex_body[c.begin]].jQ.transpose() * c.center;
  jvertices.resize(vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i)
    jvertices[i] = bodies[vertex_body[i]].jQ.transpose() * vertices[i];
}

VecX Model::neutral() const {
  VecX q = VecX::Zero(nq);
  if (floating_base) q[6] = 1.0;  // quaternion w
  for (const Joint& j : joints) q[j.q_index] = std::clamp(0.0, j.lower, j.upper);
  return q;
}

}  // namespace simplan
