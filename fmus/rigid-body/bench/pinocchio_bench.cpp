// Pinocchio side of scripts/bench-rigid-body.sh: the same algorithms as bench/panda.rs on the
// same states, timed the same way (best of several repeats of a loop over all states).
// Usage: pinocchio_bench <urdf> <tip frame> <states file> <repeats> <rounds>
// ns per call = the best (minimum) over <repeats> timings of <rounds> passes over all states:
// the minimum is robust against other processes on a shared machine.
// States file: first line "<nq> <count>", then per state q, qd, qdd, tau (nq numbers each).
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

using Vec = Eigen::VectorXd;

struct State {
  Vec q, qd, qdd, tau;
};

static double best_ns_per_call(const std::vector<State> &states, int repeats, int rounds,
                               const std::function<double(const State &)> &call) {
  double best = 1e300;
  volatile double sink = 0.0;
  for (int repeat = 0; repeat < repeats; ++repeat) {
    double checksum = 0.0;
    auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < rounds; ++r)
      for (const State &s : states) checksum += call(s);
    auto t1 = std::chrono::steady_clock::now();
    sink = sink + checksum;
    double ns = std::chrono::duration<double, std::nano>(t1 - t0).count() /
                (double(rounds) * double(states.size()));
    best = std::min(best, ns);
  }
  return best;
}

int main(int argc, char **argv) {
  if (argc != 6) {
    std::cerr << "usage: pinocchio_bench <urdf> <tip frame> <states file> <repeats> <rounds>\n";
    return 2;
  }
  pinocchio::Model model;
  pinocchio::urdf::buildModel(argv[1], model);
  pinocchio::Data data(model);
  const auto tip = model.getFrameId(argv[2]);
  std::ifstream in(argv[3]);
  int nq = 0, count = 0;
  in >> nq >> count;
  if (!in || nq != model.nq) {
    std::cerr << "states file " << argv[3] << " does not match the model (nq " << model.nq << ")\n";
    return 1;
  }
  std::vector<State> states(count);
  for (State &s : states) {
    s.q.resize(nq), s.qd.resize(nq), s.qdd.resize(nq), s.tau.resize(nq);
    for (int i = 0; i < nq; ++i) in >> s.q[i];
    for (int i = 0; i < nq; ++i) in >> s.qd[i];
    for (int i = 0; i < nq; ++i) in >> s.qdd[i];
    for (int i = 0; i < nq; ++i) in >> s.tau[i];
  }
  const int repeats = std::stoi(argv[4]);
  const int rounds = std::stoi(argv[5]);
  pinocchio::Data::Matrix6x J(6, model.nv);
  J.setZero();
  using pinocchio::Convention;
  auto report = [&](const char *name, const std::function<double(const State &)> &call) {
    std::printf("%s %.1f\n", name, best_ns_per_call(states, repeats, rounds, call));
  };
  report("fk", [&](const State &s) {
    pinocchio::forwardKinematics(model, data, s.q);
    return data.oMi[model.njoints - 1].translation()[0];
  });
  report("jacobian", [&](const State &s) {
    pinocchio::computeFrameJacobian(model, data, s.q, tip, pinocchio::LOCAL_WORLD_ALIGNED, J);
    return J(0, 0);
  });
  report("rnea", [&](const State &s) { return pinocchio::rnea(model, data, s.q, s.qd, s.qdd)[0]; });
  report("crba_local", [&](const State &s) {
    return pinocchio::crba(model, data, s.q, Convention::LOCAL)(0, 1);
  });
  report("crba_world", [&](const State &s) {
    return pinocchio::crba(model, data, s.q, Convention::WORLD)(0, 1);
  });
  report("aba_local", [&](const State &s) {
    return pinocchio::aba(model, data, s.q, s.qd, s.tau, Convention::LOCAL)[0];
  });
  report("aba_world", [&](const State &s) {
    return pinocchio::aba(model, data, s.q, s.qd, s.tau, Convention::WORLD)[0];
  });
  report("gravity", [&](const State &s) {
    return pinocchio::computeGeneralizedGravity(model, data, s.q)[0];
  });
  report("nle", [&](const State &s) {
    return pinocchio::nonLinearEffects(model, data, s.q, s.qd)[0];
  });
  return 0;
}
