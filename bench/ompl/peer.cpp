// The OMPL peer of bench/ompl/run.sh: OMPL's planners (Debian's libompl-dev) on an agripath
// world, with agripath's constraint set compiled here: the terrain of eq. 8 (Gaussian
// mountains over a base), the minimum clearance, the ceiling, the space, the pitch limit,
// keep-out cylinders and the optional maximum height above ground.
//
// A motion is checked as agripath samples a polyline: split into ceil(length / spacing)
// equal pieces, each allowed when min(agl(a), agl(b)) - 2 e - K d^2 / 8 >= min_agl, with agl
// above the exact terrain, e agripath's height-field error bound and K its curvature bound.
// agripath's own bound is min(agl_field(a), agl_field(b)) - e - K d^2 / 8 with
// |agl_field - agl| <= e, so a motion valid here is feasible under agripath's model (the
// runner checks that on every path and on random polylines).
//
//   ompl-peer WORLD PLANNER SECONDS SEED        plan; one JSON line on standard output
//   ompl-peer WORLD check N SEED                 N random 3-corner polylines and the verdict
//   ompl-peer WORLD verify FILE 0                the verdict on each polyline of FILE (one a
//                                                line: the point count, then x y z of each)
//
// PLANNER: rrtconnect (first solution, then the simplifier), informedrrtstar, bitstar (the
// best path found in SECONDS). The world file is written by bench/ompl/world.py.

#include <ompl/base/MotionValidator.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;

struct Mountain { double x, y, h, xs, ys; };
struct Cylinder { double x, y, r, top; };

struct World {
  double lo[3], hi[3], start[3], goal[3];
  double base = 0, min_agl = 0, max_alt = 0, tan_pitch = 0, spacing = 50, e = 0, k = 0;
  double max_agl = std::numeric_limits<double>::infinity();
  double max_path = std::numeric_limits<double>::infinity();
  std::vector<Mountain> mountains;
  std::vector<Cylinder> cylinders;

  double ground(double x, double y) const {
    double z = base;
    for (const auto& m : mountains) {
      double u = (x - m.x) / m.xs, v = (y - m.y) / m.ys;
      z += m.h * std::exp(-(u * u) - v * v);
    }
    return z;
  }

  bool point_ok(const double* p) const {
    for (int i = 0; i < 3; ++i)
      if (p[i] < lo[i] || p[i] > hi[i]) return false;
    if (p[2] > max_alt) return false;
    double agl = p[2] - ground(p[0], p[1]);
    if (agl - 2 * e < min_agl || agl + 2 * e > max_agl) return false;
    for (const auto& c : cylinders)
      if (p[2] <= c.top && std::hypot(p[0] - c.x, p[1] - c.y) < c.r) return false;
    return true;
  }

  // The part of segment a-b below the cylinder's top, and its horizontal distance to the axis.
  static bool hits(const Cylinder& c, const double* a, const double* b) {
    double t0 = 0, t1 = 1;
    if (std::isfinite(c.top)) {
      double dz = b[2] - a[2];
      if (std::abs(dz) < 1e-12) {
        if (a[2] > c.top) return false;
      } else {
        double t = (c.top - a[2]) / dz;
        if (dz > 0) t1 = std::min(t1, t); else t0 = std::max(t0, t);
        if (t0 > t1) return false;
      }
    }
    double ax = a[0] + t0 * (b[0] - a[0]), ay = a[1] + t0 * (b[1] - a[1]);
    double bx = a[0] + t1 * (b[0] - a[0]), by = a[1] + t1 * (b[1] - a[1]);
    double ex = bx - ax, ey = by - ay, len2 = ex * ex + ey * ey;
    double t = len2 > 0 ? std::clamp(((c.x - ax) * ex + (c.y - ay) * ey) / len2, 0.0, 1.0) : 0.0;
    return std::hypot(ax + t * ex - c.x, ay + t * ey - c.y) < c.r;
  }

  bool motion_ok(const double* a, const double* b) const {
    double dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
    double dh = std::hypot(dx, dy), d = std::sqrt(dh * dh + dz * dz);
    if (std::abs(dz) > tan_pitch * dh) return false;
    for (const auto& c : cylinders)
      if (hits(c, a, b)) return false;
    int n = std::max(1, (int)std::ceil(d / spacing));
    double piece_h = dh / n, bend = k * piece_h * piece_h / 8;
    double prev[3] = {a[0], a[1], a[2]};
    double prev_agl = a[2] - ground(a[0], a[1]);
    for (int s = 1; s <= n; ++s) {
      double t = (double)s / n;
      double q[3] = {a[0] + t * dx, a[1] + t * dy, a[2] + t * dz};
      for (int i = 0; i < 3; ++i)
        if (q[i] < lo[i] || q[i] > hi[i]) return false;
      double agl = q[2] - ground(q[0], q[1]);
      if (std::min(prev_agl, agl) - 2 * e - bend < min_agl) return false;
      if (std::max(prev_agl, agl) + 2 * e + bend > max_agl) return false;
      if (std::max(prev[2], q[2]) > max_alt) return false;
      prev[0] = q[0]; prev[1] = q[1]; prev[2] = q[2];
      prev_agl = agl;
    }
    return true;
  }
};

static World read_world(const char* file) {
  std::ifstream in(file);
  if (!in) { std::cerr << file << ": cannot read the world\n"; std::exit(2); }
  World w;
  std::string key;
  while (in >> key) {
    if (key == "box") in >> w.lo[0] >> w.hi[0] >> w.lo[1] >> w.hi[1] >> w.lo[2] >> w.hi[2];
    else if (key == "start") in >> w.start[0] >> w.start[1] >> w.start[2];
    else if (key == "goal") in >> w.goal[0] >> w.goal[1] >> w.goal[2];
    else if (key == "base") in >> w.base;
    else if (key == "min_agl") in >> w.min_agl;
    else if (key == "max_agl") in >> w.max_agl;
    else if (key == "max_alt") in >> w.max_alt;
    else if (key == "max_path") in >> w.max_path;
    else if (key == "pitch_deg") { double p; in >> p; w.tan_pitch = std::tan(p * M_PI / 180); }
    else if (key == "spacing") in >> w.spacing;
    else if (key == "error_bound") in >> w.e;
    else if (key == "mountain") { Mountain m; in >> m.x >> m.y >> m.h >> m.xs >> m.ys; w.mountains.push_back(m); }
    else if (key == "cylinder") {
      Cylinder c; std::string top; in >> c.x >> c.y >> c.r >> top;
      c.top = top == "inf" ? std::numeric_limits<double>::infinity() : std::stod(top);
      w.cylinders.push_back(c);
    } else { std::cerr << file << ": unknown key " << key << "\n"; std::exit(2); }
  }
  for (const auto& m : w.mountains) {
    double s = std::min(m.xs, m.ys);
    w.k += 2 * std::abs(m.h) / (s * s);
  }
  w.hi[2] = std::min(w.hi[2], w.max_alt);
  return w;
}

class Motions : public ob::MotionValidator {
 public:
  Motions(const ob::SpaceInformationPtr& si, const World& w) : ob::MotionValidator(si), w_(w) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const double* a = s1->as<ob::RealVectorStateSpace::StateType>()->values;
    const double* b = s2->as<ob::RealVectorStateSpace::StateType>()->values;
    bool ok = si_->isValid(s2) && w_.motion_ok(a, b);
    if (ok) ++valid_; else ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last) const override {
    bool ok = checkMotion(s1, s2);
    if (!ok) {
      if (last.first) si_->copyState(last.first, s1);
      last.second = 0;
    }
    return ok;
  }
 private:
  const World& w_;
};

static void put(std::ostream& o, const double* p) {
  o << "[" << p[0] << "," << p[1] << "," << p[2] << "]";
}

int main(int argc, char** argv) {
  if (argc != 5) { std::cerr << "usage: ompl-peer WORLD PLANNER|check SECONDS|N SEED\n"; return 2; }
  World w = read_world(argv[1]);
  std::string planner = argv[2];
  unsigned long seed = std::stoul(argv[4]);
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed);
  std::cout.precision(17);
  if (planner == "check") {
    // Random polylines start -> p -> goal through the box, and this checker's verdict.
    int n = std::stoi(argv[3]);
    ompl::RNG rng;
    std::cout << "[";
    for (int i = 0; i < n; ++i) {
      double p[3];
      for (int j = 0; j < 3; ++j) p[j] = rng.uniformReal(w.lo[j], w.hi[j]);
      bool ok = w.point_ok(p) && w.motion_ok(w.start, p) && w.motion_ok(p, w.goal);
      std::cout << (i ? "," : "") << "{\"valid\":" << (ok ? "true" : "false") << ",\"path\":[";
      put(std::cout, w.start); std::cout << ","; put(std::cout, p); std::cout << ",";
      put(std::cout, w.goal); std::cout << "]}";
    }
    std::cout << "]\n";
    return 0;
  }
  if (planner == "verify") {
    std::ifstream in(argv[3]);
    std::size_t n;
    std::cout << "[";
    bool first_line = true;
    while (in >> n) {
      std::vector<double> p(3 * n);
      for (auto& v : p) in >> v;
      bool ok = n >= 2;
      for (std::size_t i = 0; ok && i < n; ++i) ok = w.point_ok(&p[3 * i]);
      for (std::size_t i = 0; ok && i + 1 < n; ++i) ok = w.motion_ok(&p[3 * i], &p[3 * i + 3]);
      std::cout << (first_line ? "" : ",") << (ok ? "true" : "false");
      first_line = false;
    }
    std::cout << "]\n";
    return 0;
  }
  double seconds = std::stod(argv[3]);
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  for (int i = 0; i < 3; ++i) { bounds.setLow(i, w.lo[i]); bounds.setHigh(i, w.hi[i]); }
  space->setBounds(bounds);
  og::SimpleSetup ss(space);
  auto si = ss.getSpaceInformation();
  ss.setStateValidityChecker([&w](const ob::State* s) {
    return w.point_ok(s->as<ob::RealVectorStateSpace::StateType>()->values);
  });
  si->setMotionValidator(std::make_shared<Motions>(si, w));
  ob::ScopedState<> start(space), goal(space);
  for (int i = 0; i < 3; ++i) { start[i] = w.start[i]; goal[i] = w.goal[i]; }
  ss.setStartAndGoalStates(start, goal);
  auto pdef = ss.getProblemDefinition();
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  double first = -1;
  pdef->setIntermediateSolutionCallback(
      [&](const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost&) {
        if (first < 0) first = std::chrono::duration<double>(clock::now() - t0).count();
      });
  if (planner == "rrtconnect") ss.setPlanner(std::make_shared<og::RRTConnect>(si));
  else if (planner == "informedrrtstar") ss.setPlanner(std::make_shared<og::InformedRRTstar>(si));
  else if (planner == "bitstar") ss.setPlanner(std::make_shared<og::BITstar>(si));
  else { std::cerr << "unknown planner " << planner << "\n"; return 2; }
  ss.setup();
  t0 = clock::now();
  auto status = ss.solve(seconds);
  double solved_s = std::chrono::duration<double>(clock::now() - t0).count();
  bool exact = status == ob::PlannerStatus::EXACT_SOLUTION;
  if (planner == "rrtconnect") {
    first = solved_s;
    if (exact) ss.simplifySolution();
  }
  double total = std::chrono::duration<double>(clock::now() - t0).count();
  std::cout << "{\"planner\":\"" << planner << "\",\"seed\":" << seed << ",\"solved\":"
            << (exact ? "true" : "false") << ",\"first_s\":" << (first < 0 ? -1 : first)
            << ",\"total_s\":" << total;
  if (exact) {
    auto& path = ss.getSolutionPath();
    std::cout << ",\"length_m\":" << path.length() << ",\"path\":[";
    for (std::size_t i = 0; i < path.getStateCount(); ++i) {
      if (i) std::cout << ",";
      put(std::cout, path.getState(i)->as<ob::RealVectorStateSpace::StateType>()->values);
    }
    std::cout << "]";
  }
  std::cout << "}\n";
  return 0;
}
