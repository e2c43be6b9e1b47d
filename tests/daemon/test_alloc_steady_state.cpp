// STYLE.md rule 7 checked on the running daemon's threads: the simulated vehicle is held in the
// cave (the map stops growing within seconds) while every scan still goes through the whole
// pipeline, a plan is made every period and the link streams setpoints. Between two instants in
// that steady state, every stage thread of the staged pipeline allocates nothing: the sensor,
// the ingest stage (scan insertion and the period's map snapshot), the polyhedron, DER, graph and
// planning stages and the flight-controller link. The serial pipeline's single planning thread
// (the latency baseline) is printed, not asserted. Every stage thread's counts are printed for
// bench/RESULTS.md.
//
// This executable is linked with topex_rt_alloc_counter, which replaces operator new and delete
// and, outside sanitizer builds, the C allocation functions (so C libraries' working memory
// counts too) with counting versions, and reads every thread's counts by its name.

#include <gtest/gtest.h>

#include <spdlog/logger.h>

#include <pthread.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "topex/config/config.hpp"
#include "topex/daemon/fc_link_thread.hpp"
#include "topex/daemon/serial_pipeline.hpp"
#include "topex/daemon/sim_sensor.hpp"
#include "topex/daemon/staged_pipeline.hpp"
#include "topex/fc/udp_socket.hpp"
#include "topex/sim/cave_generator.hpp"
#include "topex_rt/alloc_counter.hpp"
#include "topex_rt/deadline_monitor.hpp"

namespace topex::daemon {
namespace {

namespace ac = rt::alloc_counter;
using namespace std::chrono_literals;

// Long enough for the held vehicle's map to saturate and every start-up reservation to be made;
// TOPEX_ALLOC_SETTLE_S and TOPEX_ALLOC_WINDOW_S override them for measurements.
double envSeconds(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::atof(v) : fallback;
}

rt::DeadlineMonitorConfig monitorConfig(bool staged) {
  rt::DeadlineMonitorConfig m;
  if (staged) {
    m.stages = {{"sensor", 50ms}, {"ingest", 50ms},   {"polyhedron", 100ms}, {"der", 100ms},
                {"graph", 200ms}, {"planning", 200ms}, {"fc_link", 10ms}};
  } else {
    m.stages = {{"sensor", 50ms}, {"planning", 500ms}, {"fc_link", 10ms}};
  }
  m.end_to_end_budget = 500ms;
  return m;
}

struct ThreadFigure {
  std::string name;
  int found = 0;
  ac::Counts counts;
};

// The whole in-process daemon minus its main loop: simulator (held), pipeline, FC link.
class HeldDaemon {
 public:
  explicit HeldDaemon(const std::string& pipeline, bool hold = true)
      : autopilot_("127.0.0.1:0"),
        monitor_(clock_, monitorConfig(pipeline == "staged")) {
    config_.pipeline = pipeline;
    config_.fc.bind = "127.0.0.1:0";
    config_.fc.send = "127.0.0.1:" + std::to_string(autopilot_.localAddress().port);
    const rt::TimePoint t0 = clock_.now();
    if (pipeline == "staged") {
      pipeline_ = std::make_unique<StagedPipeline>(core_.explorer, config_, clock_, monitor_, t0);
    } else {
      pipeline_ = std::make_unique<SerialPipeline>(core_.explorer, config_, clock_, monitor_, t0);
    }
    link_ = std::make_unique<FcLinkThread>(config_, clock_, monitor_, *pipeline_,
                                           std::make_shared<spdlog::logger>("alloc-test"));
    sim_ = std::make_unique<SimSensor>(generateCave(core_.cave), core_, config_.sensor_stage,
                                       clock_, monitor_, *pipeline_, t0);
    sim_->setHold(hold);
  }
  ~HeldDaemon() { stop(); }

  void start() {
    pipeline_->start();
    link_->start();
    sim_->start();
  }
  void stop() {
    if (sim_) sim_->stop();
    if (link_) link_->stop();
    if (pipeline_) pipeline_->stop();
  }

  // Every named thread's counts over `window`, read after `settle` of steady state.
  std::vector<ThreadFigure> measure(const std::vector<std::string>& names, double settle_s,
                                    double window_s) {
    std::this_thread::sleep_for(std::chrono::duration<double>(settle_s));
    const std::vector<ac::ThreadCounts> before = ac::threads();
    scans_before_ = pipeline_->stats().scans_planned;
    std::this_thread::sleep_for(std::chrono::duration<double>(window_s));
    const std::vector<ac::ThreadCounts> after = ac::threads();
    scans_in_window_ = pipeline_->stats().scans_planned - scans_before_;
    const SimStats sim = sim_->stats();
    std::printf("simulator: %llu scans (%llu refused), %llu resyncs\n",
                static_cast<unsigned long long>(sim.scans),
                static_cast<unsigned long long>(sim.scans_refused),
                static_cast<unsigned long long>(sim.lag_resyncs));
    std::vector<ThreadFigure> out;
    for (const std::string& name : names) {
      ThreadFigure f;
      f.name = name;
      f.counts = ac::between(before, after, name, &f.found);
      out.push_back(f);
    }
    return out;
  }

  std::uint64_t scansInWindow() const { return scans_in_window_; }
  const SimSensor& sim() const { return *sim_; }
  const StagedPipeline* staged() const { return dynamic_cast<const StagedPipeline*>(pipeline_.get()); }
  const Pipeline& pipeline() const { return *pipeline_; }

 private:
  TopexConfig core_ = defaultConfig();
  DaemonConfig config_;
  fc::UdpSocket autopilot_;  // takes the setpoints; nobody reads them
  rt::SteadyClock clock_;
  rt::DeadlineMonitor monitor_;
  std::unique_ptr<Pipeline> pipeline_;
  std::unique_ptr<FcLinkThread> link_;
  std::unique_ptr<SimSensor> sim_;
  std::uint64_t scans_before_ = 0;
  std::uint64_t scans_in_window_ = 0;
};

void print(const std::string& pipeline, const std::vector<ThreadFigure>& figures,
           std::uint64_t scans, double window_s) {
  std::printf("%s pipeline, %.1f s window, %llu scans planned in it:\n", pipeline.c_str(),
              window_s, static_cast<unsigned long long>(scans));
  // Per scan planned, so a stage's per-scan work and its per-period work can be told apart
  // (five scans a 0.5 s planning period).
  const double per = scans > 0 ? 1.0 / static_cast<double>(scans) : 0.0;
  for (const ThreadFigure& f : figures) {
    std::printf("  %-14s threads %d  allocations %8llu  bytes %11llu  deallocations %8llu"
                "  per scan %8.1f allocations %10.0f bytes\n",
                f.name.c_str(), f.found, static_cast<unsigned long long>(f.counts.allocations),
                static_cast<unsigned long long>(f.counts.bytes),
                static_cast<unsigned long long>(f.counts.deallocations),
                static_cast<double>(f.counts.allocations) * per,
                static_cast<double>(f.counts.bytes) * per);
  }
}

const ThreadFigure& figure(const std::vector<ThreadFigure>& figures, const std::string& name) {
  for (const ThreadFigure& f : figures) {
    if (f.name == name) return f;
  }
  static const ThreadFigure none;
  return none;
}

void expectAllocationFree(const std::vector<ThreadFigure>& figures,
                          const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    const ThreadFigure& f = figure(figures, name);
    EXPECT_EQ(f.found, 1) << "thread " << name << " is not running";
    EXPECT_EQ(f.counts.allocations, 0u)
        << name << " allocated " << f.counts.bytes << " bytes in steady state";
  }
}

TEST(AllocCounterRegistry, ReadsAnotherThreadsCountsByName) {
  std::atomic<int> phase{0};
  std::thread worker([&] {
    pthread_setname_np(pthread_self(), "alloc-worker");
    phase.store(1);
    while (phase.load() != 2) std::this_thread::sleep_for(1ms);
    auto* p = new std::vector<int>(100);
    asm volatile("" : : "g"(p) : "memory");  // keeps the pair from being elided
    delete p;
    phase.store(3);
    while (phase.load() != 4) std::this_thread::sleep_for(1ms);
  });
  while (phase.load() != 1) std::this_thread::sleep_for(1ms);
  const auto before = ac::threads();
  phase.store(2);
  while (phase.load() != 3) std::this_thread::sleep_for(1ms);
  const auto after = ac::threads();
  int found = 0;
  const ac::Counts c = ac::between(before, after, "alloc-worker", &found);
  EXPECT_EQ(found, 1);
  EXPECT_EQ(c.allocations, 2u) << "the vector object and its elements";
  EXPECT_EQ(c.deallocations, 2u);
  EXPECT_EQ(c.bytes, sizeof(std::vector<int>) + 100 * sizeof(int));
  phase.store(4);
  worker.join();
  bool exited_listed = false;
  for (const ac::ThreadCounts& t : ac::threads()) {
    if (t.name == "alloc-worker" && !t.running) exited_listed = true;
  }
  EXPECT_TRUE(exited_listed) << "an exited thread keeps its counts and name";
}

const std::vector<std::string> kStagedThreads = {"topex-sim",  "topex-ingest", "topex-fc",
                                                 "topex-poly", "topex-der",    "topex-graph",
                                                 "topex-plan"};

TEST(AllocSteadyState, StagedPipelineStageThreadsAllocateNothing) {
  const double settle = envSeconds("TOPEX_ALLOC_SETTLE_S", 10.0);
  const double window = envSeconds("TOPEX_ALLOC_WINDOW_S", 5.0);
  HeldDaemon d("staged");
  d.start();
  // On a loaded machine the stages go over their budgets, thin scans and cast fewer rays, and
  // the held vehicle's map takes longer to stop growing (a growing region set or graph
  // allocates). So up to three windows: the first without an allocation is the steady state.
  // An allocation per scan or per period shows in every one of them.
  std::vector<ThreadFigure> figures;
  for (int attempt = 0; attempt < 3; ++attempt) {
    figures = d.measure(kStagedThreads, attempt == 0 ? settle : 0.0, window);
    print("staged", figures, d.scansInWindow(), window);
    bool clean = true;
    for (const ThreadFigure& f : figures) clean = clean && f.counts.allocations == 0;
    if (clean) break;
  }
  d.stop();
  ASSERT_GT(d.scansInWindow(), static_cast<std::uint64_t>(5 * window)) << "scans flowed";
  EXPECT_LT(d.sim().stats().distance_m, 0.5) << "held: the map must stop growing";
  // DER: Alg. 1 on the tracker's scratch, the changes in a pooled list, no region growing;
  // planning: the replica refreshed in place, the plan's path in a pooled buffer.
  expectAllocationFree(figures, {"topex-der", "topex-plan"});
  expectAllocationFree(figures, {"topex-sim", "topex-ingest", "topex-poly", "topex-fc"});
  // The graph stage re-links the changed regions every period on its GraphScratch.
  expectAllocationFree(figures, {"topex-graph"});
  const PipelineStats s = d.pipeline().stats();
  EXPECT_EQ(s.point_buffer_misses, 0u) << "every scan's points in a recycled buffer";
  EXPECT_GT(s.point_buffer_takes, 0u);
  // Every plan's path in a pooled buffer; the held vehicle's unchanged path sent again in one.
  EXPECT_EQ(s.plan_paths.copied, 0u);
  EXPECT_EQ(s.plan_paths.grown, 0u);
  EXPECT_GT(s.plan_paths.reshared, 0u);
  // The snapshots went down the chain in reused buffers, none copied for want of one.
  const StagedPipeline& p = *d.staged();
  EXPECT_EQ(p.mapSnapshotStats().copies_no_buffer, 0u);
  EXPECT_GT(p.regionSnapshotsReused(), 10u);
  EXPECT_EQ(p.regionSnapshotsCopied(), 0u);
  EXPECT_GT(p.graphSnapshotsReused(), 0u);
  EXPECT_EQ(p.graphSnapshotsCopied(), 0u);
  std::printf("  region sets: %llu in reused buffers, %llu copied; graphs: %llu reused, %llu copied\n",
              static_cast<unsigned long long>(p.regionSnapshotsReused()),
              static_cast<unsigned long long>(p.regionSnapshotsCopied()),
              static_cast<unsigned long long>(p.graphSnapshotsReused()),
              static_cast<unsigned long long>(p.graphSnapshotsCopied()));
}

TEST(AllocSteadyState, SerialPipelineStageThreadsAllocateNothing) {
  const double settle = envSeconds("TOPEX_ALLOC_SETTLE_S", 10.0);
  const double window = envSeconds("TOPEX_ALLOC_WINDOW_S", 5.0);
  HeldDaemon d("serial");
  d.start();
  const std::vector<ThreadFigure> figures =
      d.measure({"topex-sim", "topex-fc", "topex-plan"}, settle, window);
  print("serial", figures, d.scansInWindow(), window);
  d.stop();
  ASSERT_GT(d.scansInWindow(), static_cast<std::uint64_t>(5 * window)) << "scans flowed";
  expectAllocationFree(figures, {"topex-sim", "topex-fc"});
  EXPECT_EQ(d.pipeline().stats().point_buffer_misses, 0u);
}

// Not a check: the figures of a growing flight (the vehicle explores the cave) for
// bench/RESULTS.md. Run with --gtest_also_run_disabled_tests.
TEST(AllocSteadyState, DISABLED_GrowingFlightFigures) {
  const double settle = envSeconds("TOPEX_ALLOC_SETTLE_S", 20.0);
  const double window = envSeconds("TOPEX_ALLOC_WINDOW_S", 20.0);
  for (const std::string kind : {"staged", "serial"}) {
    HeldDaemon d(kind, false);
    d.start();
    const std::vector<ThreadFigure> figures =
        d.measure(kind == "staged" ? kStagedThreads
                                   : std::vector<std::string>{"topex-sim", "topex-fc", "topex-plan"},
                  settle, window);
    print(kind + " (flying)", figures, d.scansInWindow(), window);
    if (const StagedPipeline* p = d.staged()) {
      const MapSnapshotStats s = p->mapSnapshotStats();
      std::printf("  snapshots since start: %llu published, %llu cells copied, %llu nodes created, "
                  "%llu copies with no buffer free, %llu full resyncs, %llu log overflows, "
                  "%llu catch-ups\n",
                  static_cast<unsigned long long>(s.published),
                  static_cast<unsigned long long>(s.cells_copied),
                  static_cast<unsigned long long>(s.nodes_created),
                  static_cast<unsigned long long>(s.copies_no_buffer),
                  static_cast<unsigned long long>(s.full_resyncs),
                  static_cast<unsigned long long>(s.log_overflows),
                  static_cast<unsigned long long>(s.catch_ups));
    }
    d.stop();
    std::printf("  flown %.1f m, point buffer misses %llu\n", d.sim().stats().distance_m,
                static_cast<unsigned long long>(d.pipeline().stats().point_buffer_misses));
  }
}

}  // namespace
}  // namespace topex::daemon
