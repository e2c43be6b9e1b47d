#include "topex/planning/global_planner.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <queue>
#include <set>
#include <utility>

namespace topex {

std::optional<FrontierChoice> selectGlobalFrontier(const TopologicalGraph& graph,
                                                   const Eigen::Vector3d& p) {
  std::optional<FrontierChoice> best;
  for (const auto& [id, node] : graph.nodes()) {
    if (node.kind != NodeKind::Frontier) continue;
    // Eq. (2): Volume(N_f) · 1 / (Distance(N_f, p) + 1).
    const double score = node.volume / ((node.position - p).norm() + 1.0);
    if (!best || score > best->score) best = FrontierChoice{id, score};
  }
  return best;
}

std::optional<FrontierChoice> selectGlobalFrontierAlongGraph(const TopologicalGraph& graph,
                                                             const Eigen::Vector3d& p,
                                                             int start_node, double gamma) {
  const GraphNode* start = graph.node(start_node);
  if (start == nullptr) return selectGlobalFrontier(graph, p);
  std::map<int, double> distance;
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  distance[start_node] = (start->position - p).norm();
  open.emplace(distance[start_node], start_node);
  while (!open.empty()) {
    const auto [d, current] = open.top();
    open.pop();
    if (d > distance[current]) continue;  // stale entry
    // Frontier nodes are leaves: their positions lie in unknown space.
    if (graph.node(current)->kind == NodeKind::Frontier) continue;
    for (int next : graph.neighbours(current)) {
      const std::optional<GraphEdge> e = graph.edge(current, next);
      if (!e) continue;
      const double candidate = d + e->cost;
      auto known = distance.find(next);
      if (known == distance.end() || candidate < known->second) {
        distance[next] = candidate;
        open.emplace(candidate, next);
      }
    }
  }
  std::optional<FrontierChoice> best;
  for (const auto& [id, node] : graph.nodes()) {
    if (node.kind != NodeKind::Frontier) continue;
    auto known = distance.find(id);
    const double d =
        known != distance.end() ? known->second : gamma * (node.position - p).norm();
    const double score = node.volume / (d + 1.0);  // Eq. (2)
    if (!best || score > best->score) best = FrontierChoice{id, score};
  }
  return best;
}

namespace {

// How the search reached a node: through a graph edge or a shortcut through uncertainty.
struct Link {
  int parent = -1;
  bool shortcut = false;
  std::vector<Eigen::Vector3d> path;  // parent → node
};

void appendPath(std::vector<Eigen::Vector3d>& out, const std::vector<Eigen::Vector3d>& path) {
  for (const Eigen::Vector3d& x : path) {
    // Consecutive links share their joint: keep it once.
    if (!out.empty() && (out.back() - x).norm() < 1e-9) continue;
    out.push_back(x);
  }
}

}  // namespace

// Algorithm 3. A* over the graph's nodes with the Euclidean distance to the goal as heuristic
// (admissible for γ ≥ 1 up to A*'s goal tolerance: edge and cylinder A* costs are path lengths,
// the latter at least the Euclidean distance less that tolerance). For the expanded N*,
// Γ_adj is every node within σ plus N*'s graph neighbours (an edge is usable whatever its
// length). Frontier nodes other than the goal are leaves at uncertain positions — an A* path to a
// DER centroid ends in unknown space — so they are neither expanded nor relaxed.
GraphPath planThroughUncertainty(const TopologicalGraph& graph, const OccupancyMap& map,
                                 int start_node, int goal_node,
                                 const GlobalPlannerParams& params) {
  GraphPath result;
  const GraphNode* start = graph.node(start_node);
  const GraphNode* goal = graph.node(goal_node);
  if (start == nullptr || goal == nullptr) return result;
  if (start_node == goal_node) {
    result.nodes = {start_node};
    result.waypoints = {start->position};
    result.cost = 0.0;
    return result;
  }

  std::map<int, double> g;                  // cost so far; absent = ∞
  std::map<int, Link> links;                // best known way in
  std::set<int> closed;                     // Γ_close
  // One cylinder A* per node pair per call (A* relaxes each pair at most once per direction;
  // the cache makes that explicit and serves the reverse direction).
  std::map<std::pair<int, int>, Path> astar_cache;
  using Entry = std::pair<double, int>;     // (g + h, node)
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;  // Γ_open, lazy deletion

  auto heuristic = [&](const GraphNode& n) { return (n.position - goal->position).norm(); };
  g[start_node] = 0.0;
  open.emplace(heuristic(*start), start_node);

  while (!open.empty()) {
    const int current = open.top().second;  // line 4: LowestCostNode
    open.pop();
    if (closed.contains(current)) continue;  // stale entry
    if (current == goal_node) break;  // line 5: PathTrace below
    closed.insert(current);
    const GraphNode& expanded = *graph.node(current);
    const double g_current = g[current];

    // Γ_adj ← AdjacentNodesInDistance(G, N*, σ) ∪ graph neighbours of N*.
    std::set<int> adjacent;
    for (NodeKind kind : {NodeKind::Coverage, NodeKind::Frontier}) {
      for (int id : graph.nodesWithin(expanded.position, params.sigma, kind)) adjacent.insert(id);
    }
    for (int id : graph.neighbours(current)) adjacent.insert(id);

    for (int next : adjacent) {
      if (next == current || closed.contains(next)) continue;
      const GraphNode& candidate = *graph.node(next);
      // Frontier nodes other than the goal never enter Γ_open, so they are never expanded.
      if (candidate.kind == NodeKind::Frontier && next != goal_node) continue;

      double c_ref = 0.0;
      Link link;
      link.parent = current;
      if (auto e = graph.edge(current, next)) {
        // HasEdge: C_ref ← g(N*) + edge cost (the paper's "N_adj.cost()" is a typo for g(N*)).
        c_ref = g_current + e->cost;
        link.path = e->path.empty()
                        ? std::vector<Eigen::Vector3d>{expanded.position, candidate.position}
                        : std::move(e->path);
      } else {
        // No edge: C_ref ← g(N*) + γ · Cost(CylinderAstarPath(N*, N_adj)), searched from the
        // expanded node (always a traversable position) towards N_adj.
        std::vector<Eigen::Vector3d> shortcut;
        double shortcut_cost = 0.0;
        if (auto hit = astar_cache.find({next, current}); hit != astar_cache.end()) {
          if (!hit->second.found()) continue;
          shortcut.assign(hit->second.waypoints.rbegin(), hit->second.waypoints.rend());
          shortcut_cost = hit->second.cost;
        } else {
          auto cached = astar_cache.find({current, next});
          if (cached == astar_cache.end()) {
            cached = astar_cache
                         .emplace(std::pair{current, next},
                                  cylinderAstar(map, expanded.position, candidate.position,
                                                params.astar))
                         .first;
          }
          if (!cached->second.found()) continue;
          shortcut = cached->second.waypoints;
          shortcut_cost = cached->second.cost;
        }
        c_ref = g_current + params.gamma * shortcut_cost;
        link.shortcut = true;
        // Pin the joints to the node positions so consecutive links meet; a frontier goal keeps
        // the A* end (within goal tolerance), its centroid may lie inside unknown or occupied space.
        if ((shortcut.front() - expanded.position).norm() > 1e-9) {
          shortcut.insert(shortcut.begin(), expanded.position);
        }
        if (candidate.kind == NodeKind::Coverage &&
            (shortcut.back() - candidate.position).norm() > 1e-9) {
          shortcut.push_back(candidate.position);
        }
        link.path = std::move(shortcut);
      }

      auto known = g.find(next);
      if (known == g.end() || c_ref < known->second) {
        // UpdateNodeCostAndParent
        g[next] = c_ref;
        links[next] = std::move(link);
        open.emplace(c_ref + heuristic(candidate), next);
      }
    }
  }

  if (!g.contains(goal_node) || !links.contains(goal_node)) return result;

  // PathTrace from the goal back to the start.
  std::vector<int> reversed{goal_node};
  for (int n = goal_node; n != start_node;) {
    n = links.at(n).parent;
    reversed.push_back(n);
  }
  result.nodes.assign(reversed.rbegin(), reversed.rend());
  result.cost = g.at(goal_node);
  result.waypoints.push_back(start->position);
  for (std::size_t i = 1; i < result.nodes.size(); ++i) {
    const Link& link = links.at(result.nodes[i]);
    if (link.shortcut) ++result.shortcuts;
    appendPath(result.waypoints, link.path);
  }
  return result;
}

}  // namespace topex
