// TeleopController::step() and the FK + Jacobian + DLS core against OROCOS KDL's
// ChainFkSolverPos_recursive + ChainJntToJacSolver + ChainIkSolverVel_wdls on the same 6R chain,
// in one binary and one run; prints the ratios at the end. Also one LatencyEstimator::update()
// (6 joints, default 31 candidate delays; --benchmark_filter=Latency). Every loop's inputs are
// precomputed: the loops time the computations, not the inputs' sin/cos.
//   build-*/tests/bench/control_bench [--benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolvervel_wdls.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "kdl_chain.hpp"
#include "teleop/control/dls_ik.hpp"
#include "teleop/control/haptic_renderer.hpp"
#include "teleop/control/latency_estimator.hpp"
#include "teleop/control/priority_ik.hpp"
#include "teleop/control/robots.hpp"
#include "teleop/control/serial_chain.hpp"
#include "teleop/control/teleop_controller.hpp"

namespace {

using namespace teleop;           // NOLINT(google-build-using-namespace)
using namespace teleop::control;  // NOLINT(google-build-using-namespace)

JointVector nominal() {
  JointVector q;
  q << 0.0, 0.3, 2.8, 0.0, 0.9, 0.0;
  return q;
}

/// Inputs of the timed loops, precomputed so that a loop times the computation alone (a sin and
/// a cos per iteration are ~20 ns, 3-4 % of a control step): kInputs samples, cycled.
constexpr std::size_t kInputs = 10000;

/// A slightly varying configuration so nothing is constant-folded: nominal() + 1e-4 sin(0.001 i).
const std::vector<JointVector>& wobbled_joints() {
  static const std::vector<JointVector> q = [] {
    std::vector<JointVector> out(kInputs);
    for (std::size_t i = 0; i < kInputs; ++i) {
      out[i] = nominal() + JointVector::Constant(1e-4 * std::sin(0.001 * static_cast<double>(i)));
    }
    return out;
  }();
  return q;
}

/// The master tip path of the step benchmarks [m]: 10 s at 1 kHz, 30 mm at 1 Hz along x, 10 mm
/// in z (the jump back at the end of the 10 s is part of the workload).
const std::vector<Vector3>& master_path() {
  static const std::vector<Vector3> path = [] {
    std::vector<Vector3> out(kInputs);
    for (std::size_t i = 0; i < kInputs; ++i) {
      const double t = 0.001 * static_cast<double>(i);
      out[i] = Vector3(0.03 * std::sin(6.28 * t), 0.0, 0.01 * std::cos(3.0 * t));
    }
    return out;
  }();
  return path;
}

void bm_teleop_step(benchmark::State& state) {
  TeleopController controller(robots::puma560_like(), TeleopControllerConfig{});
  controller.reset(nominal());
  StepInput in;
  in.engaged = true;
  in.dt_s = 0.001;
  in.measured_joints = nominal();
  const std::vector<Vector3>& path = master_path();
  std::size_t i = 0;
  for (auto _ : state) {
    in.master_position = path[i];
    i = (i + 1) % kInputs;
    StepOutput out = controller.step(in);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(bm_teleop_step);

void bm_teleop_step_ma15(benchmark::State& state) {
  TeleopControllerConfig c;
  c.filters.master.type = FilterKind::kMovingAverage;
  c.slave.feedback = FeedbackSource::kMeasured;
  TeleopController controller(robots::puma560_like(), c);
  controller.reset(nominal());
  StepInput in;
  in.engaged = true;
  in.dt_s = 0.001;
  in.measured_joints = nominal();
  const std::vector<Vector3>& path = master_path();
  std::size_t i = 0;
  for (auto _ : state) {
    in.master_position = path[i];
    i = (i + 1) % kInputs;
    in.measured_joints = controller.command();
    StepOutput out = controller.step(in);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(bm_teleop_step_ma15);

/// The default step with a constrain axis through the start tip (depth stop 10 mm in, pressed by
/// the 30 mm motion), a sphere and a half-space beside it (docs/fixtures.md).
void bm_teleop_step_fixtures(benchmark::State& state) {
  TeleopControllerConfig c;
  const Vector3 p0 = SerialChain(robots::puma560_like()).forward(nominal()).translation();
  c.fixtures.axis.mode = AxisMode::kConstrain;
  c.fixtures.axis.entry_m = p0;
  c.fixtures.axis.target_m = p0 + Vector3(0.012, 0.0, 0.0);
  c.fixtures.axis.depth_margin_m = 0.002;
  c.fixtures.axis.align_tool = state.range(0) != 0;
  c.fixtures.region_count = 2;
  c.fixtures.regions[0] = {RegionShape::kSphere, p0 + Vector3(0.0, 0.05, 0.0), Vector3::Zero(),
                           0.02, false};
  c.fixtures.regions[1] = {RegionShape::kHalfSpace, p0 - Vector3(0.0, 0.0, 0.05),
                           Vector3(0.0, 0.0, -1.0), 0.0, false};
  TeleopController controller(robots::puma560_like(), c);
  controller.reset(nominal());
  StepInput in;
  in.engaged = true;
  in.dt_s = 0.001;
  in.measured_joints = nominal();
  const std::vector<Vector3>& path = master_path();
  std::size_t i = 0;
  for (auto _ : state) {
    in.master_position = path[i];
    i = (i + 1) % kInputs;
    StepOutput out = controller.step(in);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(bm_teleop_step_fixtures)->Arg(0)->Arg(1);  // without / with the tool alignment

/// One HapticRenderer::step (defaults, haptics on, passivity on) on a hand pressing a wall.
void bm_haptic_step(benchmark::State& state) {
  HapticConfig c;
  c.enabled = true;
  HapticRenderer renderer(c, HapticDeviceLimits{});
  HapticInput in;
  in.active = true;
  long i = 0;
  for (auto _ : state) {
    const double t = 0.001 * static_cast<double>(i++ % 10000);
    in.hand_position_m = Vector3(0.003 * std::sin(6.28 * t), 0.0, 0.0);
    in.deviation_m = Vector3(std::max(in.hand_position_m.x(), 0.0), 0.0, 0.0);
    HapticOutput out = renderer.step(in);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(bm_haptic_step);

void bm_core_fk_jac_dls(benchmark::State& state) {
  const SerialChain chain(robots::puma560_like());
  const DampedLeastSquares dls(0.05, 5e-3);
  Vector6 dx;
  dx << 1e-4, -2e-4, 5e-5, 1e-3, 0.0, -2e-3;
  const std::vector<JointVector>& joints = wobbled_joints();
  std::size_t i = 0;
  for (auto _ : state) {
    const JointVector& q = joints[i];
    i = (i + 1) % kInputs;
    Isometry3 tip;
    Matrix6 jac;
    chain.forward_and_jacobian(q, tip, jac);
    DlsResult r = dls.solve(jac, dx);
    benchmark::DoNotOptimize(tip);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(bm_core_fk_jac_dls);

/// The tip-first priority IK with the limits inside the solver (not yet in the controller's step):
/// FK + Jacobian + PriorityIk::solve, one demand inside the box and one that saturates a joint.
void bm_core_fk_jac_priority(benchmark::State& state) {
  const SerialChain chain(robots::puma560_like());
  const PriorityIk ik(PriorityIkConfig{});
  JointLimits limits;
  limits.position_min = chain.position_min();
  limits.position_max = chain.position_max();
  limits.velocity_max = chain.velocity_max();
  limits.max_increment = JointVector::Constant(0.005);
  const double scale = state.range(0) == 0 ? 1.0 : 20.0;  // 20x: beyond the velocity limits
  Vector6 dx;
  dx << 1e-4, -2e-4, 5e-5, 1e-3, 0.0, -2e-3;
  dx *= scale;
  const std::vector<JointVector>& joints = wobbled_joints();
  std::size_t i = 0;
  for (auto _ : state) {
    const JointVector& q = joints[i];
    i = (i + 1) % kInputs;
    Isometry3 tip;
    Matrix6 jac;
    chain.forward_and_jacobian(q, tip, jac);
    const PriorityIkResult r = ik.solve(jac, dx, step_bounds(limits, q, 1e-3));
    benchmark::DoNotOptimize(tip);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(bm_core_fk_jac_priority)->Arg(0)->Arg(1);

void bm_kdl_fk_jac_wdls(benchmark::State& state) {
  const KDL::Chain chain = test::make_kdl_chain(robots::puma560_like());
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac_solver(chain);
  KDL::ChainIkSolverVel_wdls ik(chain);
  ik.setLambda(0.05);
  KDL::JntArray q(6);
  KDL::JntArray qdot(6);
  KDL::Jacobian jac(6);
  KDL::Frame tip;
  const KDL::Twist dx(KDL::Vector(1e-4, -2e-4, 5e-5), KDL::Vector(1e-3, 0.0, -2e-3));
  const std::vector<JointVector>& joints = wobbled_joints();
  std::size_t i = 0;
  for (auto _ : state) {
    const JointVector& qv = joints[i];
    i = (i + 1) % kInputs;
    for (unsigned j = 0; j < 6; ++j) {
      q(j) = qv[static_cast<int>(j)];
    }
    fk.JntToCart(q, tip);
    jac_solver.JntToJac(q, jac);
    ik.CartToJnt(q, dx, qdot);
    benchmark::DoNotOptimize(tip);
    benchmark::DoNotOptimize(qdot);
  }
}
BENCHMARK(bm_kdl_fk_jac_wdls);

void bm_latency_estimator_update(benchmark::State& state) {
  // Inputs precomputed (1 s of a 1 Hz motion delayed by 3 ms), so only update() is timed.
  constexpr std::size_t kSamples = 1000;
  std::vector<JointVector> commanded(kSamples);
  std::vector<JointVector> measured(kSamples);
  for (std::size_t k = 0; k < kSamples; ++k) {
    const double t = 0.001 * static_cast<double>(k);
    for (int j = 0; j < 6; ++j) {
      commanded[k][j] = 0.3 * std::sin(6.28 * t + j);
      measured[k][j] = 0.3 * std::sin(6.28 * (t - 0.003) + j);
    }
  }
  LatencyEstimator estimator{LatencyEstimatorConfig{}};
  std::size_t i = 0;
  for (auto _ : state) {
    estimator.update(commanded[i], measured[i]);
    i = (i + 1) % kSamples;
    benchmark::ClobberMemory();
  }
  LatencyEstimate e = estimator.estimate();
  benchmark::DoNotOptimize(e);
}
BENCHMARK(bm_latency_estimator_update)->Name("LatencyEstimator_update");

void bm_latency_estimator_estimate(benchmark::State& state) {
  LatencyEstimator estimator{LatencyEstimatorConfig{}};
  for (int k = 0; k < 2000; ++k) {
    const double t = 0.001 * k;
    estimator.update(JointVector::Constant(0.3 * std::sin(6.28 * t)),
                     JointVector::Constant(0.3 * std::sin(6.28 * (t - 0.003))));
  }
  for (auto _ : state) {
    LatencyEstimate e = estimator.estimate();
    benchmark::DoNotOptimize(e);
  }
}
BENCHMARK(bm_latency_estimator_estimate)->Name("LatencyEstimator_estimate");

/// Console output plus the per-iteration times, for the ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Iteration || r.aggregate_name == "median") {
        const std::string key =
            r.run_name.function_name + (r.run_name.args.empty() ? "" : "/" + r.run_name.args);
        real_ns_[key] = r.GetAdjustedRealTime();
        cpu_ns_[key] = r.GetAdjustedCPUTime();
      }
    }
  }
  /// Per-iteration CPU time [ns] of benchmark `name` (the one to compare on a loaded machine).
  [[nodiscard]] double cpu_ns(const std::string& name) const { return find(cpu_ns_, name); }
  /// Per-iteration wall time [ns].
  [[nodiscard]] double real_ns(const std::string& name) const { return find(real_ns_, name); }

 private:
  static double find(const std::map<std::string, double>& m, const std::string& name) {
    const auto it = m.find(name);
    return it == m.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
  }
  std::map<std::string, double> real_ns_;
  std::map<std::string, double> cpu_ns_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) {
    return 1;
  }
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  for (const bool cpu : {true, false}) {
    auto t = [&](const char* name) { return cpu ? reporter.cpu_ns(name) : reporter.real_ns(name); };
    const double kdl = t("bm_kdl_fk_jac_wdls");
    const double core = t("bm_core_fk_jac_dls");
    const double step = t("bm_teleop_step");
    const double step_ma = t("bm_teleop_step_ma15");
    const double priority = t("bm_core_fk_jac_priority/0");
    const double priority_limited = t("bm_core_fk_jac_priority/1");
    std::printf(
        "\n[%s time] KDL FK+Jacobian+WDLS %.1f ns; ours FK+Jacobian+DLS %.1f ns; "
        "TeleopController::step %.1f ns (MA15 + measured feedback %.1f ns)\n",
        cpu ? "CPU" : "wall", kdl, core, step, step_ma);
    std::printf(
        "[%s time] ratio KDL / core = %.2fx; KDL / whole step = %.2fx (target >= 10x, issue 14); "
        "KDL / step(MA15, measured) = %.2fx\n",
        cpu ? "CPU" : "wall", kdl / core, kdl / step, kdl / step_ma);
    std::printf(
        "[%s time] FK+Jacobian+PriorityIk %.1f ns (a joint saturated: %.1f ns); ratio KDL / it = "
        "%.2fx (%.2fx)\n",
        cpu ? "CPU" : "wall", priority, priority_limited, kdl / priority, kdl / priority_limited);
    const double fixtures = t("bm_teleop_step_fixtures/0");
    const double aligned = t("bm_teleop_step_fixtures/1");
    std::printf(
        "[%s time] step with fixtures (constrain axis, stop, 2 regions) %.1f ns = %.2fx the "
        "plain step (with the tool alignment %.1f ns = %.2fx); HapticRenderer::step %.1f ns\n",
        cpu ? "CPU" : "wall", fixtures, fixtures / step, aligned, aligned / step,
        t("bm_haptic_step"));
  }
  return 0;
}
