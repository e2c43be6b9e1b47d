#include "topex/mission/lockstep_mission.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace topex {

namespace {

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double rank = q * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(rank));
  const size_t hi = std::min(values.size() - 1, lo + 1);
  return values[lo] + (values[hi] - values[lo]) * (rank - static_cast<double>(lo));
}

double medianRate(const std::vector<TimelineRow>& timeline, size_t rows) {
  if (rows < 2) return 0.0;
  std::vector<double> rates;
  rates.reserve(rows - 1);
  for (size_t i = 1; i < rows; ++i) {
    const double dt = timeline[i].t - timeline[i - 1].t;
    if (dt > 0.0) rates.push_back((timeline[i].explored_m3 - timeline[i - 1].explored_m3) / dt);
  }
  return percentile(std::move(rates), 0.5);
}

// Index of the first row holding `fraction` of the final explored volume.
size_t activeEndRow(const std::vector<TimelineRow>& timeline, double fraction) {
  const double target = fraction * timeline.back().explored_m3;
  for (size_t i = 0; i < timeline.size(); ++i) {
    if (timeline[i].explored_m3 >= target) return i;
  }
  return timeline.size() - 1;
}

}  // namespace

double plateauWindow(const MissionParams& params, double diagonal, double max_speed) {
  if (params.plateau_window <= 0.0) return 0.0;
  const double transit = max_speed > 0.0 ? params.plateau_crossings * diagonal / max_speed : 0.0;
  return std::max(params.plateau_window, transit);
}

double explorationEfficiency(const std::vector<TimelineRow>& timeline) {
  return medianRate(timeline, timeline.size());
}

double activeExplorationEnd(const std::vector<TimelineRow>& timeline, double fraction) {
  if (timeline.empty()) return 0.0;
  return timeline[activeEndRow(timeline, fraction)].t;
}

double activeExplorationEfficiency(const std::vector<TimelineRow>& timeline, double fraction) {
  if (timeline.empty()) return 0.0;
  return medianRate(timeline, activeEndRow(timeline, fraction) + 1);
}

LockstepMission::LockstepMission(const VoxelWorld& world, const Eigen::Vector3d& start,
                                 double start_yaw, const LidarParams& lidar,
                                 const VehicleParams& vehicle, const GroundTruthParams& truth,
                                 const MissionParams& params)
    : world_(world),
      start_(start),
      start_yaw_(start_yaw),
      lidar_(lidar),
      vehicle_params_(vehicle),
      truth_(world, start, truth),
      params_(params) {}

MissionResult LockstepMission::run(ExplorationPlanner& planner,
                                   const std::function<void(const MissionProgress&)>& on_second) {
  using Clock = std::chrono::steady_clock;
  MissionResult result;
  result.reachable_volume_m3 = truth_.reachableVolume();
  Vehicle vehicle(start_, start_yaw_, vehicle_params_);

  const double dt = params_.vehicle_dt;
  const int steps_per_scan =
      std::max(1, static_cast<int>(std::lround(1.0 / (lidar_.params().rate_hz * dt))));
  const int steps_per_second = static_cast<int>(std::lround(1.0 / dt));
  const long max_steps = static_cast<long>(std::ceil(params_.time_limit / dt));
  const Eigen::AlignedBox3d& reach = truth_.reachableBounds();
  const double plateau_window = plateauWindow(
      params_, reach.isEmpty() ? 0.0 : reach.diagonal().norm(), vehicle_params_.max_speed);
  result.plateau_window_s = plateau_window;

  std::vector<double> step_ms;
  double second_max_ms = 0.0;
  bool in_collision = false;
  double last_gain_time = 0.0;
  double last_explored = 0.0;
  PlanOutput plan;

  auto record_second = [&](double t) {
    TimelineRow row;
    row.t = t;
    row.explored_m3 = truth_.exploredVolume();
    row.detected_m3 = truth_.detectedVolume();
    row.position = vehicle.position();
    row.speed = vehicle.velocity().norm();
    row.planner_ms = second_max_ms;
    row.coverage = truth_.coverage();
    result.timeline.push_back(row);
    second_max_ms = 0.0;
    if (row.explored_m3 > last_explored + 1e-9) {
      last_explored = row.explored_m3;
      last_gain_time = t;
    }
    const double cov = row.coverage;
    if (!result.time_to_50_s && cov >= 0.5) result.time_to_50_s = t;
    if (!result.time_to_90_s && cov >= 0.9) result.time_to_90_s = t;
    if (on_second) {
      on_second({t, row.explored_m3, cov, row.position, plan.goal, plan.mode});
    }
  };

  long step = 0;
  for (; step <= max_steps; ++step) {
    const double t = static_cast<double>(step) * dt;
    if (step % steps_per_scan == 0) {
      const Scan scan = lidar_.scan(world_, vehicle.position(), vehicle.yaw(), t, &truth_);
      const Pose pose{vehicle.position(), vehicle.yaw()};
      const auto begin = Clock::now();
      plan = planner.step(scan, pose, t);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - begin).count();
      step_ms.push_back(ms);
      second_max_ms = std::max(second_max_ms, ms);
      ++result.scans;
      if (plan.path_changed) {
        if (plan.path.empty()) {
          vehicle.clearPath();
        } else {
          vehicle.setPath(plan.path);
        }
      }
    }
    if (step % steps_per_second == 0) {
      record_second(t);
      if (plan.status == PlannerStatus::Complete) {
        result.completed = true;
        result.stop_reason = "complete";
        break;
      }
      if (truth_.coverage() >= params_.stop_at_coverage) {
        result.stop_reason = "coverage target";
        break;
      }
      if (plateau_window > 0.0 && t >= plateau_window) {
        const size_t rows = result.timeline.size();
        const size_t back = std::min(rows - 1, static_cast<size_t>(std::lround(plateau_window)));
        const TimelineRow& then = result.timeline[rows - 1 - back];
        if (result.timeline.back().explored_m3 - then.explored_m3 <
            params_.plateau_gain * result.reachable_volume_m3) {
          result.stop_reason = "plateau";
          break;
        }
      }
      // A transit as long as the plateau window allows may see nothing new at all either.
      if (t - last_gain_time > std::max(params_.stall_timeout, plateau_window)) {
        result.stop_reason = "stalled";
        break;
      }
    }
    if (step % steps_per_scan == 0) {
      result.trajectory.push_back(
          {t, vehicle.position(), vehicle.yaw(), vehicle.velocity().norm()});
    }
    vehicle.step(dt);
    result.max_speed_ms = std::max(result.max_speed_ms, vehicle.velocity().norm());
    const bool colliding = world_.sphereCollides(vehicle.position(), vehicle_params_.collision_radius);
    if (colliding && !in_collision) {
      ++result.collisions;
      result.collision_events.push_back({t + dt, vehicle.position(), vehicle.yaw(),
                                         vehicle.velocity().norm()});
    }
    in_collision = colliding;
  }
  if (result.stop_reason.empty()) result.stop_reason = "time limit";

  result.sim_time_s = result.timeline.empty() ? 0.0 : result.timeline.back().t;
  result.explored_volume_m3 = truth_.exploredVolume();
  result.detected_volume_m3 = truth_.detectedVolume();
  result.coverage = truth_.coverage();
  result.efficiency_m3s = explorationEfficiency(result.timeline);
  result.efficiency_active_m3s = activeExplorationEfficiency(result.timeline);
  result.active_time_s = activeExplorationEnd(result.timeline);
  result.distance_m = vehicle.distanceFlown();
  result.avg_speed_ms = result.sim_time_s > 0.0 ? result.distance_m / result.sim_time_s : 0.0;
  result.planner_ms_p50 = percentile(step_ms, 0.5);
  result.planner_ms_p99 = percentile(step_ms, 0.99);
  result.planner_ms_max = step_ms.empty() ? 0.0 : *std::max_element(step_ms.begin(), step_ms.end());
  return result;
}

}  // namespace topex
