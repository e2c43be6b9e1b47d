#include "topex/daemon/sim_sensor.hpp"

#include "topex/daemon/carrot.hpp"

#include <algorithm>
#include <vector>
#include <chrono>
#include <cmath>
#include <thread>
#include <utility>

namespace topex::daemon {

namespace {

rt::Duration fromSeconds(double s) {
  return std::chrono::duration_cast<rt::Duration>(std::chrono::duration<double>(s));
}

// The part of `path` still ahead of `position`: from the end of the segment nearest to it.
std::vector<Eigen::Vector3d> remainingPath(const std::vector<Eigen::Vector3d>& path,
                                           const Eigen::Vector3d& position) {
  if (path.size() < 2) return path;
  const std::size_t segment = projectOnPath(path, position).segment;
  return {path.begin() + static_cast<std::ptrdiff_t>(segment) + 1, path.end()};
}

// How far behind the clock the loop may fall before it stops catching up step by step.
constexpr long kMaxCatchUpSteps = 5;

}  // namespace

SimSensor::SimSensor(GeneratedWorld world, const TopexConfig& core, const StageSettings& thread,
                     const rt::Clock& clock, rt::DeadlineMonitor& monitor, Pipeline& pipeline,
                     rt::TimePoint t0, const std::optional<Pose>& resume_at)
    : world_(std::move(world)),
      start_(resume_at ? resume_at->position : world_.start),
      core_(core),
      thread_settings_(thread),
      clock_(clock),
      monitor_(monitor),
      stage_(monitor.stage("sensor")),
      pipeline_(pipeline),
      t0_(t0),
      dt_(fromSeconds(core.mission.vehicle_dt)),
      steps_per_scan_(std::max(
          1L, std::lround(1.0 / (core.lidar.rate_hz * core.mission.vehicle_dt)))),
      truth_(world_.world, world_.start, core.truth),
      lidar_(core.lidar),
      vehicle_(start_, resume_at ? resume_at->yaw : world_.start_yaw, core.vehicle) {
  for (int k = 0; k < 3; ++k) position_[k].store(start_[k]);
  // A scan holds at most one point per beam.
  pipeline_.reservePointBuffers(static_cast<std::size_t>(lidar_.beamCount()));
}

SimSensor::~SimSensor() { stop(); }

void SimSensor::start() {
  if (thread_) return;
  rt::StageThreadConfig tc;
  tc.name = "topex-sim";
  tc.core = thread_settings_.core;
  tc.fifo_priority = thread_settings_.fifo_priority;
  thread_.emplace(tc, [this](std::stop_token stop) { run(std::move(stop)); });
}

void SimSensor::stop() {
  if (thread_ && !stopped_.load()) {
    thread_->stop();
    stopped_.store(true);
  }
}

void SimSensor::run(std::stop_token stop) {
  rt::TimePoint next = clock_.now();
  while (!stop.stop_requested()) {
    const rt::TimePoint now = clock_.now();
    if (now < next) {
      // Sleeps in slices of at most 20 ms so a stop is seen promptly whatever the clock.
      std::this_thread::sleep_for(std::min<rt::Duration>(next - now, std::chrono::milliseconds(20)));
      continue;
    }
    tick(now);
    next += dt_;
    if (clock_.now() - next > kMaxCatchUpSteps * dt_) {
      // Behind by more than a few steps: carry on from now instead of a burst of steps, so the
      // simulated world stays on the wall clock the planner is judged by.
      next = clock_.now();
      lag_resyncs_.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

void SimSensor::tick(rt::TimePoint now) {
  // Follow the planner's newest path, as LockstepMission does after each step; while held,
  // brake and stay, and take up the newest path again after.
  const bool hold = hold_.load(std::memory_order_relaxed);
  if (hold != holding_) {
    holding_ = hold;
    if (hold) {
      vehicle_.clearPath();
    } else if (!plan_.waypoints().empty()) {
      // Take the path up again from where the vehicle stopped, not from its first waypoint.
      vehicle_.setPath(remainingPath(plan_.waypoints(), vehicle_.position()));
    }
  }
  if (!hold && pipeline_.latestPlan(PlanReader::Sensor, plan_) &&
      plan_.path_version != applied_version_) {
    applied_version_ = plan_.path_version;
    if (plan_.waypoints().empty()) {
      vehicle_.clearPath();
    } else {
      vehicle_.setPath(plan_.waypoints());
    }
    paths_applied_.fetch_add(1, std::memory_order_relaxed);
  }
  if (step_ % steps_per_scan_ == 0) {
    ScanMessage message;
    if (!pipeline_.takePointBuffer(message.scan.points)) {
      // None back yet (a ring edge discarded a scan and its buffer): one allocation, counted.
      message.scan.points.reserve(static_cast<std::size_t>(lidar_.beamCount()));
    }
    const double t = std::chrono::duration<double>(now - t0_).count();
    lidar_.scanInto(world_.world, vehicle_.position(), vehicle_.yaw(), t, message.scan, &truth_);
    message.pose = Pose{vehicle_.position(), vehicle_.yaw()};
    message.stamp = now;
    message.seq = scans_.load(std::memory_order_relaxed);
    if (!pipeline_.pushScan(std::move(message))) refused_.fetch_add(1, std::memory_order_relaxed);
    scans_.fetch_add(1, std::memory_order_relaxed);
    monitor_.record(stage_, now, clock_.now(), now);
    coverage_.store(truth_.coverage(), std::memory_order_relaxed);
    explored_.store(truth_.exploredVolume(), std::memory_order_relaxed);
  }
  vehicle_.step(core_.mission.vehicle_dt);
  // A collision with the ground truth is a recorded failure, never silently ignored.
  const bool colliding =
      world_.world.sphereCollides(vehicle_.position(), core_.vehicle.collision_radius);
  if (colliding && !in_collision_) collisions_.fetch_add(1, std::memory_order_relaxed);
  in_collision_ = colliding;
  for (int k = 0; k < 3; ++k) position_[k].store(vehicle_.position()[k], std::memory_order_relaxed);
  ++step_;
}

Eigen::Vector3d SimSensor::position() const {
  return Eigen::Vector3d(position_[0].load(std::memory_order_relaxed),
                         position_[1].load(std::memory_order_relaxed),
                         position_[2].load(std::memory_order_relaxed));
}

SimStats SimSensor::stats() const {
  SimStats s;
  s.scans = scans_.load(std::memory_order_relaxed);
  s.scans_refused = refused_.load(std::memory_order_relaxed);
  s.paths_applied = paths_applied_.load(std::memory_order_relaxed);
  s.lag_resyncs = lag_resyncs_.load(std::memory_order_relaxed);
  s.coverage = coverage_.load(std::memory_order_relaxed);
  s.explored_m3 = explored_.load(std::memory_order_relaxed);
  s.reachable_m3 = truth_.reachableVolume();  // fixed at construction
  s.collisions = collisions_.load(std::memory_order_relaxed);
  s.start_position = start_;
  if (stopped_.load() || !thread_) {
    s.distance_m = vehicle_.distanceFlown();
    s.position = vehicle_.position();
  }
  return s;
}

std::optional<rt::StageThreadApplied> SimSensor::applied() const {
  if (!thread_) return std::nullopt;
  return thread_->applied();
}

}  // namespace topex::daemon
