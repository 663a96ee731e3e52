// The peer of `edm bench kernel`: Pinocchio's C++ algorithms on the same URDF, timed the same
// way (each call timed separately with two CLOCK_MONOTONIC reads, warm-up first, the same
// smooth sweep of joint states, medians and tails of the per-call times in ns).
//
// Timed, the spacecraft as a free-flyer root (JointModelFreeFlyer, as in the fixtures):
//   crba_z_local  pinocchio::crba (Convention::LOCAL: spacecraft body axes, what edm uses) and
//                 the 6x6 Cholesky solve Z = -A^-1 B (A = H[0:6, 0:6], B = H[0:6, 6:]),
//                 Eigen's fixed-size LLT on the upper triangle crba fills;
//   crba_z_world  the same with Convention::WORLD (Pinocchio's other variant; the faster of
//                 the two is the fair peer);
//   rnea          pinocchio::rnea(q, v, a) (inverse dynamics, zero gravity, moving base);
//   nle           pinocchio::nonLinearEffects(q, v) (C(q, v) v, zero gravity);
//   aba           pinocchio::aba(q, v, tau) (forward dynamics, zero gravity, moving base).
// Compiled header-only (-O3 -march=native; no explicit template instantiation, nothing linked
// from the wheel), so every algorithm is built for this CPU. The model is Pinocchio's own
// reading of the URDF (dump_model.py, by the wheel's Python module), rebuilt here joint by
// joint with the same joint types; it is checked against that Python model's Z2 first.
//
// Usage: bench_pinocchio MODEL.txt [ITERATIONS [WARMUP]]
//        bench_pinocchio MODEL.txt --z2 q1,q2,...   (print Z2 at q as JSON, for the cross-check)
// Output: one JSON object per line.

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Model = pinocchio::Model;
using Data = pinocchio::Data;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

inline long long now_ns() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<long long>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

// The state sweep of `edm bench kernel` (clients/cli/src/bench_cmd.rs): joint j at sample k.
struct Sweep {
  int n;
  void at(long k, Eigen::VectorXd &q, Eigen::VectorXd &qd, Eigen::VectorXd &qdd) const {
    const double t = static_cast<double>(k) * 1e-3;
    for (int j = 0; j < n; ++j) {
      const double w = 0.5 + 0.1 * j;
      q[j] = 0.8 * std::sin(w * t + j);
      qd[j] = 0.8 * w * std::cos(w * t + j);
      qdd[j] = -0.8 * w * w * std::sin(w * t + j);
    }
  }
};

// Pinocchio's configuration: the free-flyer pose (identity; body-axes results do not depend
// on it) followed by the joint angles, an unbounded revolute joint as (cos, sin).
void full_config(const Model &model, const Eigen::VectorXd &qj, Eigen::VectorXd &q) {
  q.setZero();
  q[6] = 1.0;  // quaternion w (x, y, z, w order)
  for (int i = 2; i < model.njoints; ++i) {
    const auto k = static_cast<size_t>(i);
    const int at = model.idx_qs[k];
    const double x = qj[i - 2];
    if (model.nqs[k] == 2) {
      q[at] = std::cos(x);
      q[at + 1] = std::sin(x);
    } else {
      q[at] = x;
    }
  }
}

// Z = -A^-1 B from the upper triangle of H (all crba fills).
inline void z_from_h(const Eigen::MatrixXd &h, int n, Eigen::Matrix<double, 6, Eigen::Dynamic> &z) {
  Matrix6 a = h.topLeftCorner<6, 6>();
  Eigen::LLT<Matrix6, Eigen::Upper> llt(a);
  z.noalias() = -h.topRightCorner(6, n);
  llt.solveInPlace(z);
}

struct Stats {
  long long median, p99, p999, max;
};

Stats stats(std::vector<long long> &s) {
  std::sort(s.begin(), s.end());
  auto pick = [&](double p) { return s[static_cast<size_t>(std::llround((s.size() - 1) * p))]; };
  return {pick(0.5), pick(0.99), pick(0.999), s.back()};
}

// `prepare(k)` sets sample k's state (untimed: Pinocchio's configuration vector is built
// outside the timed call), `f()` is the timed call.
template <class P, class F>
Stats time_it(long iterations, long warmup, P &&prepare, F &&f) {
  for (long k = 0; k < warmup; ++k) {
    prepare(k);
    f();
  }
  std::vector<long long> samples(static_cast<size_t>(iterations));
  for (long k = 0; k < iterations; ++k) {
    prepare(k);
    const long long start = now_ns();
    f();
    samples[static_cast<size_t>(k)] = now_ns() - start;
  }
  return stats(samples);
}

void print(const char *what, const Stats &s, long iterations, int n) {
  std::printf(
      "{\"peer\": \"pinocchio\", \"what\": \"%s\", \"dof\": %d, \"iterations\": %ld, "
      "\"median_ns\": %lld, \"p99_ns\": %lld, \"p999_ns\": %lld, \"max_ns\": %lld}\n",
      what, n, iterations, s.median, s.p99, s.p999, s.max);
  std::fflush(stdout);
}

// The joint types dump_model.py writes (1-DOF joints; the unbounded ones keep (cos, sin)).
bool add_joint(Model &model, const std::string &kind, int parent, const Eigen::Vector3d &axis,
               const pinocchio::SE3 &placement, const std::string &name, int &id) {
  using namespace pinocchio;
  const auto p = static_cast<JointIndex>(parent);
  if (kind == "JointModelRX") id = static_cast<int>(model.addJoint(p, JointModelRX(), placement, name));
  else if (kind == "JointModelRY") id = static_cast<int>(model.addJoint(p, JointModelRY(), placement, name));
  else if (kind == "JointModelRZ") id = static_cast<int>(model.addJoint(p, JointModelRZ(), placement, name));
  else if (kind == "JointModelRUBX") id = static_cast<int>(model.addJoint(p, JointModelRUBX(), placement, name));
  else if (kind == "JointModelRUBY") id = static_cast<int>(model.addJoint(p, JointModelRUBY(), placement, name));
  else if (kind == "JointModelRUBZ") id = static_cast<int>(model.addJoint(p, JointModelRUBZ(), placement, name));
  else if (kind == "JointModelPX") id = static_cast<int>(model.addJoint(p, JointModelPX(), placement, name));
  else if (kind == "JointModelPY") id = static_cast<int>(model.addJoint(p, JointModelPY(), placement, name));
  else if (kind == "JointModelPZ") id = static_cast<int>(model.addJoint(p, JointModelPZ(), placement, name));
  else if (kind == "JointModelRevoluteUnaligned")
    id = static_cast<int>(model.addJoint(p, JointModelRevoluteUnaligned(axis), placement, name));
  else if (kind == "JointModelRevoluteUnboundedUnaligned")
    id = static_cast<int>(model.addJoint(p, JointModelRevoluteUnboundedUnaligned(axis), placement, name));
  else if (kind == "JointModelPrismaticUnaligned")
    id = static_cast<int>(model.addJoint(p, JointModelPrismaticUnaligned(axis), placement, name));
  else return false;
  return true;
}

pinocchio::Inertia read_inertia(std::istream &in) {
  double mass;
  Eigen::Vector3d lever;
  Eigen::Matrix3d inertia;
  in >> mass >> lever[0] >> lever[1] >> lever[2];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) in >> inertia(r, c);
  return pinocchio::Inertia(mass, lever, pinocchio::Symmetric3(inertia));
}

// Returns an error text, empty on success.
std::string load(const char *path, Model &model, std::vector<double> &check_q, std::vector<double> &check_z2) {
  std::ifstream file(path);
  if (!file) return "cannot open";
  std::string line;
  int line_no = 0;
  while (std::getline(file, line)) {
    ++line_no;
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    const std::string where = "line " + std::to_string(line_no) + ": ";
    if (tag == "root") {
      const auto root = model.addJoint(0, pinocchio::JointModelFreeFlyer(), pinocchio::SE3::Identity(), "root_joint");
      model.appendBodyToJoint(root, read_inertia(in), pinocchio::SE3::Identity());
    } else if (tag == "joint") {
      std::string name, kind;
      int parent;
      Eigen::Vector3d axis, trans;
      Eigen::Matrix3d rot;
      in >> name >> kind >> parent >> axis[0] >> axis[1] >> axis[2];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) in >> rot(r, c);
      in >> trans[0] >> trans[1] >> trans[2];
      if (!in || parent < 1 || parent >= model.njoints) return where + "malformed joint";
      int id = 0;
      if (!add_joint(model, kind, parent, axis, pinocchio::SE3(rot, trans), name, id))
        return where + "unsupported joint type " + kind;
      model.appendBodyToJoint(static_cast<pinocchio::JointIndex>(id), read_inertia(in), pinocchio::SE3::Identity());
    } else if (tag == "check" || tag == "z2") {
      auto &out = tag == "check" ? check_q : check_z2;
      double x;
      while (in >> x) out.push_back(x);
    } else if (!tag.empty()) {
      return where + "unknown line '" + tag + "'";
    }
    if (in.bad()) return where + "malformed numbers";
  }
  if (model.njoints < 3) return "no free-flyer root and joints";
  for (int i = 2; i < model.njoints; ++i)
    if (model.nvs[static_cast<size_t>(i)] != 1) return "only 1-DOF joints are supported";
  const int n = model.nv - 6;
  if (static_cast<int>(check_q.size()) != n || static_cast<int>(check_z2.size()) != 3 * n)
    return "the check state or its Z2 has the wrong size";
  return "";
}

int fail(const std::string &why) {
  std::fprintf(stderr, "bench_pinocchio: %s\n", why.c_str());
  return 2;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 2) return fail("usage: bench_pinocchio MODEL.txt [ITERATIONS [WARMUP]] | MODEL.txt --z2 q1,q2,...");
  Model model;
  std::vector<double> check_q, check_z2;
  {
    std::string why = load(argv[1], model, check_q, check_z2);
    if (!why.empty()) return fail(std::string(argv[1]) + ": " + why);
  }
  const int n = model.nv - 6;
  Data data(model);
  model.gravity.setZero();

  Eigen::VectorXd q(model.nq), v(model.nv), a(model.nv), tau(model.nv);
  Eigen::Matrix<double, 6, Eigen::Dynamic> z(6, n);

  // The rebuilt model must be the one Pinocchio's parser made: Z2 at the check state.
  {
    Eigen::VectorXd qj = Eigen::Map<Eigen::VectorXd>(check_q.data(), n);
    full_config(model, qj, q);
    pinocchio::crba(model, data, q, pinocchio::Convention::LOCAL);
    z_from_h(data.M, n, z);
    double err = 0.0, norm = 0.0;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < n; ++c) {
        const double want = check_z2[static_cast<size_t>(r * n + c)];
        err += (z(3 + r, c) - want) * (z(3 + r, c) - want);
        norm += want * want;
      }
    if (!(std::sqrt(err) <= 1e-12 * std::sqrt(norm)))
      return fail("the rebuilt model's Z2 differs from the parsed model's by " +
                  std::to_string(std::sqrt(err / norm)) + " (relative)");
  }

  if (argc >= 3 && std::string(argv[2]) == "--z2") {
    if (argc < 4) return fail("--z2 needs the joint positions");
    Eigen::VectorXd qj(n);
    std::stringstream in(argv[3]);
    std::string item;
    int j = 0;
    while (std::getline(in, item, ',')) {
      if (j >= n) return fail("--z2: more than " + std::to_string(n) + " joint positions");
      char *end = nullptr;
      qj[j++] = std::strtod(item.c_str(), &end);
      if (end == item.c_str() || *end != '\0' || !std::isfinite(qj[j - 1]))
        return fail("--z2: not a number: '" + item + "'");
    }
    if (j != n) return fail("--z2: expected " + std::to_string(n) + " joint positions");
    full_config(model, qj, q);
    pinocchio::crba(model, data, q, pinocchio::Convention::LOCAL);
    z_from_h(data.M, n, z);
    std::printf("{\"joint_names\": [");
    for (int k = 0; k < n; ++k)
      std::printf("%s\"%s\"", k ? ", " : "", model.names[static_cast<size_t>(k + 2)].c_str());
    std::printf("], \"z2\": [");
    for (int r = 3; r < 6; ++r) {
      std::printf("%s[", r > 3 ? ", " : "");
      for (int c = 0; c < n; ++c) std::printf("%s%.17g", c ? ", " : "", z(r, c));
      std::printf("]");
    }
    std::printf("]}\n");
    return 0;
  }

  long iterations = 200000, warmup = 20000;
  if (argc >= 3) iterations = std::strtol(argv[2], nullptr, 10);
  if (argc >= 4) warmup = std::strtol(argv[3], nullptr, 10);
  if (iterations < 1 || warmup < 0) return fail("ITERATIONS must be positive and WARMUP not negative");

  // A sink the compiler cannot see through, so no timed call is optimised away.
  volatile double sink = 0.0;
  Sweep sweep{n};
  Eigen::VectorXd qj(n), qdj(n), qddj(n);
  auto prepare = [&](long k) {
    sweep.at(k, qj, qdj, qddj);
    full_config(model, qj, q);
    v.head<6>() << 0.01, -0.02, 0.03, 0.02, -0.01, 0.015;
    v.tail(n) = qdj;
    a.head<6>().setZero();
    a.tail(n) = qddj;
    tau.setZero();
    tau.tail(n) = 0.1 * qddj;
  };

  print("crba_z_local", time_it(iterations, warmup, prepare, [&] {
          pinocchio::crba(model, data, q, pinocchio::Convention::LOCAL);
          z_from_h(data.M, n, z);
          sink = z(3, 0);
        }), iterations, n);
  print("crba_z_world", time_it(iterations, warmup, prepare, [&] {
          pinocchio::crba(model, data, q, pinocchio::Convention::WORLD);
          z_from_h(data.M, n, z);
          sink = z(3, 0);
        }), iterations, n);
  print("rnea", time_it(iterations, warmup, prepare, [&] {
          sink = pinocchio::rnea(model, data, q, v, a)[0];
        }), iterations, n);
  print("nle", time_it(iterations, warmup, prepare, [&] {
          sink = pinocchio::nonLinearEffects(model, data, q, v)[0];
        }), iterations, n);
  print("aba", time_it(iterations, warmup, prepare, [&] {
          sink = pinocchio::aba(model, data, q, v, tau)[0];
        }), iterations, n);

  // Self-check, by a second method: A Z = -B with A from the full symmetric H.
  prepare(1234);
  pinocchio::crba(model, data, q, pinocchio::Convention::LOCAL);
  z_from_h(data.M, n, z);
  Eigen::MatrixXd h = data.M.selfadjointView<Eigen::Upper>();
  const double residual = (h.topLeftCorner(6, 6) * z + h.topRightCorner(6, n)).norm() /
                          h.topRightCorner(6, n).norm();
  if (!(residual < 1e-12)) return fail("self-check failed: |A Z + B| / |B| = " + std::to_string(residual));
  (void)sink;
  return 0;
}
