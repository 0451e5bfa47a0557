// Side-by-side timing of Pinocchio (C++) for safetrack's `safetrack bench`.
//
// Usage: bench_pinocchio MODEL.txt       (build and run it with bench_pinocchio.sh)
//
// Times rnea, crba, aba, computeGeneralizedGravity and nonLinearEffects the way
// `safetrack bench` times its algorithms: 1000 random states, 20 passes over
// them, the best pass divided by 1000, in nanoseconds per call. Prints one JSON
// object with the keys of `safetrack bench` (rnea_ns, crba_ns, aba_ns, gravity_ns,
// velocity_product_ns) on stdout.
//
// velocity_product_ns times nonLinearEffects (C(q,v) v + g(q)), the closest
// Pinocchio call to safetrack's velocity product (one RNEA pass with a = 0).
// crba_ns and aba_ns are the faster of Pinocchio's two conventions (see below).
//
// Header-only: every algorithm is compiled here with the flags of
// bench_pinocchio.sh (-O3 -march=native), none is taken from Pinocchio's prebuilt
// libraries. For the same reason the model is not parsed here: bench_pinocchio.sh
// lets Pinocchio's Python parser load the URDF and export its joints and body
// inertias (pinocchio_oracle.export_model); this program rebuilds that model with
// addJoint / appendBodyToJoint, the calls Pinocchio's own URDF parser makes.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "pinocchio/algorithm/aba.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/joint-configuration.hpp"
#include "pinocchio/algorithm/rnea.hpp"
#include "pinocchio/multibody.hpp"

namespace {

constexpr int kStates = 1000;
constexpr int kPasses = 20;

using Vec = Eigen::VectorXd;

// Keeps results observable so the compiler cannot drop the calls.
volatile double g_sink = 0.0;

template <class F>
double best_ns_per_call(F&& call) {
  double best = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < kPasses; ++pass) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < kStates; ++i) call(i);
    const auto stop = std::chrono::steady_clock::now();
    const double ns = std::chrono::duration<double, std::nano>(stop - start).count();
    best = std::min(best, ns / kStates);
  }
  return best;
}

pinocchio::JointModel joint_of_kind(const std::string& kind, const Eigen::Vector3d& axis) {
  using namespace pinocchio;
  if (kind == "JointModelRX") return JointModelRX();
  if (kind == "JointModelRY") return JointModelRY();
  if (kind == "JointModelRZ") return JointModelRZ();
  if (kind == "JointModelRevoluteUnaligned") return JointModelRevoluteUnaligned(axis);
  if (kind == "JointModelPX") return JointModelPX();
  if (kind == "JointModelPY") return JointModelPY();
  if (kind == "JointModelPZ") return JointModelPZ();
  if (kind == "JointModelPrismaticUnaligned") return JointModelPrismaticUnaligned(axis);
  throw std::runtime_error("unsupported joint kind " + kind);
}

// Reads the text written by pinocchio_oracle.export_model.
pinocchio::Model load_model(const char* path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open the model file");
  std::string word;
  int joints = 0;
  if (!(in >> word >> joints) || word != "joints") throw std::runtime_error("no 'joints N' header");
  pinocchio::Model model;
  for (int j = 0; j < joints; ++j) {
    std::string name, kind;
    int parent = 0;
    double x[3 + 9 + 3 + 1 + 3 + 6 + 2];
    if (!(in >> name >> parent >> kind)) throw std::runtime_error("short model file");
    for (double& value : x)
      if (!(in >> value)) throw std::runtime_error("short line for joint " + name);
    const Eigen::Vector3d axis(x[0], x[1], x[2]);
    Eigen::Matrix3d rotation;
    rotation << x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11];
    const Eigen::Vector3d translation(x[12], x[13], x[14]);
    const double mass = x[15];
    const Eigen::Vector3d com(x[16], x[17], x[18]);
    Eigen::Matrix3d tensor;
    tensor << x[19], x[20], x[21], x[20], x[22], x[23], x[21], x[23], x[24];
    Eigen::VectorXd lower(1), upper(1), effort(1), velocity(1);
    lower << x[25];
    upper << x[26];
    effort << 0.0;
    velocity << 0.0;
    const pinocchio::JointIndex id = model.addJoint(
        static_cast<pinocchio::JointIndex>(parent), joint_of_kind(kind, axis),
        pinocchio::SE3(rotation, translation), name, effort, velocity, lower, upper);
    model.appendBodyToJoint(id, pinocchio::Inertia(mass, com, tensor));
  }
  return model;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: " << argv[0] << " MODEL.txt\n";
    return 2;
  }
  pinocchio::Model model;
  try {
    model = load_model(argv[1]);
  } catch (const std::exception& e) {
    std::cerr << argv[1] << ": " << e.what() << "\n";
    return 1;
  }
  model.gravity.linear(Eigen::Vector3d(0.0, 0.0, -9.80665));
  pinocchio::Data data(model);

  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Eigen::Index nv = model.nv;
  std::vector<Vec> q(kStates), v(kStates), a(kStates), tau(kStates);
  const Vec lower = model.lowerPositionLimit.cwiseMax(-3.0);
  const Vec upper = model.upperPositionLimit.cwiseMin(3.0);
  for (int i = 0; i < kStates; ++i) {
    q[i] = Vec(model.nq);
    for (Eigen::Index k = 0; k < model.nq; ++k)
      q[i][k] = lower[k] + (upper[k] - lower[k]) * 0.5 * (unit(rng) + 1.0);
    v[i] = Vec(nv);
    a[i] = Vec(nv);
    tau[i] = Vec(nv);
    for (Eigen::Index k = 0; k < nv; ++k) {
      v[i][k] = 2.0 * unit(rng);
      a[i][k] = 3.0 * unit(rng);
      tau[i][k] = 5.0 * unit(rng);
    }
  }

  const double rnea_ns = best_ns_per_call([&](int i) {
    g_sink = g_sink + pinocchio::rnea(model, data, q[i], v[i], a[i])[0];
  });
  // crba and aba take a Convention (LOCAL is the default, WORLD the other
  // implementation); the faster of the two is reported, both go to stderr.
  using pinocchio::Convention;
  const double crba_local_ns = best_ns_per_call([&](int i) {
    g_sink = g_sink + pinocchio::crba(model, data, q[i], Convention::LOCAL)(0, nv - 1);
  });
  const double crba_world_ns = best_ns_per_call([&](int i) {
    g_sink = g_sink + pinocchio::crba(model, data, q[i], Convention::WORLD)(0, nv - 1);
  });
  const double aba_local_ns = best_ns_per_call([&](int i) {
    g_sink = g_sink + pinocchio::aba(model, data, q[i], v[i], tau[i], Convention::LOCAL)[0];
  });
  const double aba_world_ns = best_ns_per_call([&](int i) {
    g_sink = g_sink + pinocchio::aba(model, data, q[i], v[i], tau[i], Convention::WORLD)[0];
  });
  const double crba_ns = std::min(crba_local_ns, crba_world_ns);
  const double aba_ns = std::min(aba_local_ns, aba_world_ns);
  const double gravity_ns = best_ns_per_call([&](int i) {
    g_sink = g_sink + pinocchio::computeGeneralizedGravity(model, data, q[i])[0];
  });
  const double nle_ns = best_ns_per_call([&](int i) {
    g_sink = g_sink + pinocchio::nonLinearEffects(model, data, q[i], v[i])[0];
  });

  std::printf(
      "{\"rnea_ns\": %.1f, \"crba_ns\": %.1f, \"aba_ns\": %.1f, \"gravity_ns\": %.1f, "
      "\"velocity_product_ns\": %.1f}\n",
      rnea_ns, crba_ns, aba_ns, gravity_ns, nle_ns);
  std::fprintf(stderr,
               "pinocchio %s, nq=%d nv=%d, best of %d passes over %d states; "
               "crba LOCAL %.1f ns, WORLD %.1f ns; aba LOCAL %.1f ns, WORLD %.1f ns\n",
               PINOCCHIO_VERSION, model.nq, model.nv, kPasses, kStates, crba_local_ns,
               crba_world_ns, aba_local_ns, aba_world_ns);
  return 0;
}
