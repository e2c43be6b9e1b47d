#include "topex/daemon/stats_json.hpp"

#include "topex/mavlink/frame.hpp"
#include "topex/mavlink/signing.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace topex::daemon {

namespace {

nlohmann::json latency(const rt::LatencyStats& s, double budget_ms, std::uint64_t misses) {
  return {{"count", s.count},   {"p50_ms", s.p50_ms}, {"p90_ms", s.p90_ms},
          {"p99_ms", s.p99_ms}, {"max_ms", s.max_ms}, {"mean_ms", s.mean_ms},
          {"budget_ms", budget_ms}, {"misses", misses}};
}

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

nlohmann::json makeStats(const StatsInputs& in) {
  nlohmann::json j;
  j["pipeline"] = in.pipeline.kind;
  j["sensor"] = in.sensor;
  j["world"] = in.world;
  j["run_s"] = in.run_s;
  j["stop_ms"] = in.stop_ms;

  const rt::EndToEndReport& e2e = in.monitor.end_to_end;
  j["end_to_end"] = latency(e2e.latency, e2e.budget_ms, e2e.misses);
  nlohmann::json stages = nlohmann::json::object();
  for (const rt::StageReport& s : in.monitor.stages) {
    nlohmann::json st = latency(s.service, s.budget_ms, s.misses);
    st["age_p50_ms"] = s.age.p50_ms;
    st["age_p99_ms"] = s.age.p99_ms;
    st["age_max_ms"] = s.age.max_ms;
    stages[s.name] = st;
  }
  j["stages"] = stages;

  nlohmann::json rings = nlohmann::json::object();
  std::uint64_t drops = 0;
  for (const RingStats& r : in.pipeline.rings) {
    rings[r.name] = {{"drops", r.drops}, {"pushed", r.pushed}, {"capacity", r.capacity},
                     {"policy", r.policy}};
    drops += r.drops;
  }
  j["rings"] = rings;
  j["drops_total"] = drops;
  // Shed work: scans skipped, and messages a stage over its budget handled with less work.
  j["shed_total"] = in.pipeline.shed + in.pipeline.degraded;
  j["skipped_scans"] = in.pipeline.shed;
  j["degraded_total"] = in.pipeline.degraded;
  j["deadline_misses_total"] = totalMisses(in.monitor);
  // Storage reserved at start-up and how often it was not enough (docs/allocation.md).
  j["point_buffers"] = {{"buffers", in.pipeline.point_buffers},
                        {"points_each", in.pipeline.point_buffer_points},
                        {"takes", in.pipeline.point_buffer_takes},
                        {"misses", in.pipeline.point_buffer_misses}};
  const PlanPathStats& pp = in.pipeline.plan_paths;
  j["plan_paths"] = {{"buffers", pp.buffers},     {"waypoints_each", pp.reserved_waypoints},
                     {"reshared", pp.reshared},   {"refreshed", pp.refreshed},
                     {"grown", pp.grown},         {"copied", pp.copied},
                     {"longest", pp.longest}};
  if (const std::optional<MapSnapshotStats>& m = in.pipeline.map_snapshots) {
    j["map_snapshots"] = {{"published", m->published},         {"cells_copied", m->cells_copied},
                          {"nodes_created", m->nodes_created}, {"copies_no_buffer", m->copies_no_buffer},
                          {"full_resyncs", m->full_resyncs},   {"log_overflows", m->log_overflows},
                          {"catch_ups", m->catch_ups}};
  } else {
    j["map_snapshots"] = nullptr;
  }

  j["datagrams"] = {{"in", in.fc.datagrams_in},
                    {"out", in.fc.frames_out},
                    {"rejected", in.fc.rejected},
                    {"send_errors", in.fc.send_errors},
                    {"recv_errors", in.fc.recv_errors}};
  nlohmann::json fcj = {{"setpoints_out", in.fc.setpoints_out},
                        {"heartbeats_out", in.fc.heartbeats_out},
                        {"status_out", in.fc.status_out},
                        {"alive", in.fc.fc_alive}};
  if (in.fc.link) {
    const fc::FcLinkCounters& c = *in.fc.link;
    fcj["heartbeats_in"] = c.fc_heartbeats;
    fcj["poses_in"] = c.poses;
    fcj["foreign_frames"] = c.foreign_frames;
    fcj["commands_in"] = c.commands;
    nlohmann::json reasons = nlohmann::json::object();
    for (std::size_t i = 0; i < mavlink::kRejectReasonCount; ++i) {
      reasons[mavlink::toString(static_cast<mavlink::RejectReason>(i))] = c.parse.rejected[i];
    }
    fcj["rejected_by_reason"] = reasons;
    nlohmann::json signing = {{"enabled", in.fc.signing},
                              {"unsigned_accepted", c.unsigned_accepted},
                              {"sign_failures", c.signing_failures}};
    for (std::size_t i = 0; i < mavlink::kSignatureCheckCount; ++i) {
      const auto check = static_cast<mavlink::SignatureCheck>(i);
      signing[mavlink::toString(check)] = c.signing.count(check);
    }
    fcj["signing"] = signing;
    fcj["commands_rejected_source"] = c.commands_rejected_source;
    fcj["commands_dropped"] = c.commands_dropped;
    fcj["acks_out"] = c.acks_out;
    fcj["acks_dropped"] = c.acks_dropped;
    fcj["poses_rejected"] = {{"nonfinite", c.poses_rejected_nonfinite},
                             {"time", c.poses_rejected_time},
                             {"jump", c.poses_rejected_jump},
                             {"odometry_frame", c.odometry_bad_frame}};
    fcj["goals_rejected_nonfinite"] = c.goals_rejected_nonfinite;
    fcj["setpoints_rejected_nonfinite"] = c.setpoints_rejected_nonfinite;
    fcj["setpoints_held"] = c.setpoints_held;
    fcj["setpoints_skipped_no_pose"] = c.setpoints_skipped_no_pose;
    fcj["pose_losses"] = c.pose_losses;
    fcj["fc_losses"] = c.fc_losses;
    fcj["hold_reason"] = fc::toString(in.fc.hold);
  }
  fcj["pose"] = in.fc.fc_pose ? nlohmann::json{{"position_enu", vec(in.fc.fc_pose->position_enu)},
                                               {"yaw_enu", in.fc.fc_pose->yaw_enu}}
                              : nlohmann::json(nullptr);
  fcj["target"] = in.fc.target ? nlohmann::json{{"position_enu", vec(in.fc.target->position_enu)},
                                                {"yaw_enu", in.fc.target->yaw_enu},
                                                {"hold", in.fc.target->hold}}
                               : nlohmann::json(nullptr);
  j["fc"] = fcj;

  nlohmann::json ex = {{"state", in.pipeline.status},
                       {"mode", in.pipeline.mode},
                       {"scans_in", in.pipeline.scans_in},
                       {"scans_planned", in.pipeline.scans_planned},
                       {"plans_out", in.pipeline.plans_out},
                       {"graph",
                        {{"nodes", in.pipeline.graph_nodes},
                         {"edges", in.pipeline.graph_edges},
                         {"coverage_nodes", in.pipeline.coverage_nodes},
                         {"frontier_nodes", in.pipeline.frontier_nodes}}}};
  ex["goal"] = in.pipeline.goal ? vec(*in.pipeline.goal) : nlohmann::json(nullptr);
  ex["resumed"] = in.resume.resumed;
  ex["known_volume_at_start_m3"] = in.resume.known_volume_at_start_m3;
  ex["graph_nodes_at_start"] = in.resume.graph_nodes_at_start;
  ex["known_volume_m3"] = in.pipeline.known_volume_m3 >= 0.0
                              ? nlohmann::json(in.pipeline.known_volume_m3)
                              : nlohmann::json(nullptr);
  if (in.sim) {
    ex["coverage"] = in.sim->coverage;
    ex["explored_m3"] = in.sim->explored_m3;
    ex["reachable_m3"] = in.sim->reachable_m3;
    ex["distance_m"] = in.sim->distance_m;
    ex["collisions"] = in.sim->collisions;
    ex["sim_scans"] = in.sim->scans;
    ex["sim_lag_resyncs"] = in.sim->lag_resyncs;
    ex["position"] = vec(in.sim->position);
    ex["start_position"] = vec(in.sim->start_position);
  }
  j["exploration"] = ex;

  nlohmann::json ck = {{"enabled", !in.state_dir.empty()}, {"state_dir", in.state_dir}};
  if (in.checkpoint) {
    const CheckpointStats& c = *in.checkpoint;
    ck["written"] = c.written;
    ck["failed"] = c.failed;
    ck["offered"] = c.offered;
    ck["superseded"] = c.superseded;
    ck["last_bytes"] = c.last_bytes;
    ck["last_write_ms"] = c.last_write_ms;
    ck["max_write_ms"] = c.max_write_ms;
    ck["mean_write_ms"] = c.mean_write_ms;
    ck["last_graph_nodes"] = c.last_graph_nodes;
    ck["final_written"] = c.final_written;
  }
  if (!in.state_dir.empty()) {
    const ResumeResult& r = in.resume.load;
    auto text = [](const std::string& s) { return s.empty() ? nlohmann::json(nullptr) : nlohmann::json(s); };
    ck["resume"] = {{"loaded", in.resume.resumed}, {"bytes", r.bytes},
                    {"load_ms", r.load_ms},        {"restore_ms", in.resume.restore_ms},
                    {"age_s", r.age_s},
                    {"error", text(r.error)},      {"moved_to", text(r.moved_to)},
                    {"removed_tmp", r.removed_tmp}};
  }
  j["checkpoint"] = ck;

  if (in.sensor_input) {
    const NetworkSensorStats& n = *in.sensor_input;
    nlohmann::json sj = {{"kind", n.kind},           {"bind", n.bind},
                         {"datagrams", n.datagrams}, {"rejected", n.rejected},
                         {"recv_errors", n.recv_errors}, {"scans", n.scans},
                         {"scans_refused", n.scans_refused}, {"scans_empty", n.scans_empty},
                         {"poses", n.poses},         {"poses_early", n.poses_early},
                         {"points_near", n.points_near}};
    nlohmann::json reasons = nlohmann::json::object();
    for (const auto& [name, count] : n.reject_reasons) reasons[name] = count;
    sj["reject_reasons"] = reasons;
    if (n.assembler) {
      const sensors::Vlp16AssemblerStats& a = *n.assembler;
      sj["vlp16"] = {{"packets", a.packets},
                     {"rotations", a.scans},
                     {"rotations_partial", a.rotations_partial},
                     {"rotations_broken", a.rotations_broken},
                     {"rotations_without_pose", a.rotations_without_pose},
                     {"rotations_unclaimed", a.rotations_unclaimed},
                     {"points_outside_pose_history", a.points_outside_pose_history},
                     {"points_over_capacity", a.points_over_capacity},
                     {"time_resets", a.time_resets},
                     {"hour_wraps", a.hour_wraps},
                     {"packet_gaps", a.packet_gaps},
                     {"poses_rejected", a.poses_rejected}};
      sj["clock_offset_s"] = n.clock_offset_s ? nlohmann::json(*n.clock_offset_s) : nlohmann::json(nullptr);
      sj["pose_clock_offset_s"] =
          n.pose_clock_offset_s ? nlohmann::json(*n.pose_clock_offset_s) : nlohmann::json(nullptr);
      sj["pose_clock_restarts"] = n.pose_clock_restarts;
    }
    if (n.reassembler) {
      const sensors::ScanReassemblerStats& r = *n.reassembler;
      sj["scan"] = {{"chunks_accepted", r.chunks_accepted}, {"scans_completed", r.scans_completed},
                    {"scans_lost", r.scans_lost},           {"scans_timed_out", r.scans_timed_out},
                    {"scans_evicted", r.scans_evicted},     {"scans_too_large", r.scans_too_large},
                    {"points_non_finite", r.points_non_finite},
                    {"sender_restarts", r.sender_restarts}};
    }
    j["sensor_input"] = sj;
  }
  if (in.recorder) {
    const RecorderStats& r = *in.recorder;
    j["recording"] = {{"recorded", r.recorded}, {"dropped", r.dropped},       {"cut", r.cut},
                      {"write_errors", r.write_errors}, {"files", r.files},
                      {"files_deleted", r.files_deleted}, {"bytes", r.bytes}};
  }
  if (in.replay) {
    j["replay"] = {{"sent", in.replay->sent},
                   {"send_errors", in.replay->send_errors},
                   {"finished", in.replay->finished},
                   {"error", in.replay->error ? nlohmann::json(*in.replay->error) : nlohmann::json(nullptr)}};
  }

  nlohmann::json threads = nlohmann::json::object();
  for (const rt::StageThreadApplied& t : in.threads) {
    threads[t.name] = {{"pinned", t.pinned()},  {"core", t.core},
                       {"pin_error", t.pin_error ? std::strerror(t.pin_error) : ""},
                       {"fifo", t.fifo()},      {"fifo_priority", t.fifo_priority},
                       {"fifo_error", t.fifo_error ? std::strerror(t.fifo_error) : ""}};
  }
  j["threads"] = threads;
  return j;
}

void writeStats(const nlohmann::json& stats, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(path + ": cannot write stats: " + std::strerror(errno));
    out << stats.dump(2) << '\n';
    if (!out) throw std::runtime_error(path + ": cannot write stats");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    throw std::runtime_error(path + ": cannot write stats: " + std::strerror(errno));
  }
}

}  // namespace topex::daemon
