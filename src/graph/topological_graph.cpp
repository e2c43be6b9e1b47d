#include "topex/graph/topological_graph.hpp"

#include "topex/common/map_assign.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

namespace topex {

TopologicalGraph TopologicalGraph::fromParts(std::vector<GraphNode> nodes,
                                             std::vector<GraphEdge> edges, int next_id) {
  auto fail = [](const std::string& why) { throw std::invalid_argument(why); };
  TopologicalGraph g;
  g.next_id_ = next_id;
  for (GraphNode& n : nodes) {
    const int id = n.id;
    if (id < 0 || id >= next_id) {
      fail("node id " + std::to_string(id) + " outside [0, " + std::to_string(next_id) + ")");
    }
    if (n.kind == NodeKind::Frontier && !g.frontier_of_der_.emplace(n.der_id, id).second) {
      fail("two frontier nodes for DER " + std::to_string(n.der_id));
    }
    if (!g.nodes_.emplace(id, std::move(n)).second) fail("node id " + std::to_string(id) + " twice");
  }
  for (GraphEdge& e : edges) {
    if (e.a == e.b || !g.nodes_.contains(e.a) || !g.nodes_.contains(e.b)) {
      fail("edge " + std::to_string(e.a) + "-" + std::to_string(e.b) + " is not between two nodes");
    }
    if (g.hasEdge(e.a, e.b)) {
      fail("edge " + std::to_string(e.a) + "-" + std::to_string(e.b) + " twice");
    }
    g.addEdge(e.a, e.b, e.cost, std::move(e.path));
  }
  return g;
}

int TopologicalGraph::addCoverageNode(const Eigen::Vector3d& position, int polyhedron_index) {
  GraphNode n;
  n.id = next_id_++;
  n.kind = NodeKind::Coverage;
  n.position = position;
  if (polyhedron_index >= 0) n.polyhedra.push_back(polyhedron_index);
  nodes_.emplace(n.id, n);
  return n.id;
}

int TopologicalGraph::addFrontierNode(int der_id, const Eigen::Vector3d& centroid, double volume) {
  // One frontier node per DER: a second call for the same DER replaces the old node.
  if (auto old = frontierNodeOfDer(der_id)) removeNode(*old);
  GraphNode n;
  n.id = next_id_++;
  n.kind = NodeKind::Frontier;
  n.position = centroid;
  n.der_id = der_id;
  n.volume = volume;
  nodes_.emplace(n.id, n);
  frontier_of_der_[der_id] = n.id;
  return n.id;
}

void TopologicalGraph::removeNode(int id) {
  auto it = nodes_.find(id);
  if (it == nodes_.end()) return;
  if (auto adj = adjacency_.find(id); adj != adjacency_.end()) {
    for (const auto& [other, e] : adj->second) {
      (void)e;
      if (auto back = adjacency_.find(other); back != adjacency_.end()) {
        back->second.erase(id);
        if (back->second.empty()) adjacency_.erase(back);
      }
    }
    adjacency_.erase(adj);
  }
  if (it->second.kind == NodeKind::Frontier) {
    auto f = frontier_of_der_.find(it->second.der_id);
    if (f != frontier_of_der_.end() && f->second == id) frontier_of_der_.erase(f);
  }
  nodes_.erase(it);
}

void TopologicalGraph::addEdge(int a, int b, double cost, std::vector<Eigen::Vector3d> path) {
  if (a == b || !nodes_.contains(a) || !nodes_.contains(b)) return;
  GraphEdge forward{a, b, cost, std::move(path)};
  GraphEdge backward{b, a, cost, forward.path};
  std::reverse(backward.path.begin(), backward.path.end());
  adjacency_[a][b] = std::move(forward);
  adjacency_[b][a] = std::move(backward);
}

void TopologicalGraph::removeEdge(int a, int b) {
  for (auto [x, y] : {std::pair{a, b}, std::pair{b, a}}) {
    auto it = adjacency_.find(x);
    if (it == adjacency_.end()) continue;
    it->second.erase(y);
    if (it->second.empty()) adjacency_.erase(it);
  }
}

void TopologicalGraph::setOnlyEdge(int a, int b, double cost,
                                   const std::vector<Eigen::Vector3d>& path) {
  if (auto row = adjacency_.find(b); row != adjacency_.end()) {
    for (auto e = row->second.begin(); e != row->second.end();) {
      if (e->first == a) {
        ++e;
        continue;
      }
      if (auto back = adjacency_.find(e->first); back != adjacency_.end()) {
        back->second.erase(b);
        if (back->second.empty()) adjacency_.erase(back);
      }
      e = row->second.erase(e);
    }
    if (row->second.empty()) adjacency_.erase(row);
  }
  if (a == b || !nodes_.contains(a) || !nodes_.contains(b)) return;
  GraphEdge& forward = adjacency_[a][b];
  forward.a = a;
  forward.b = b;
  forward.cost = cost;
  forward.path.assign(path.begin(), path.end());
  GraphEdge& backward = adjacency_[b][a];
  backward.a = b;
  backward.b = a;
  backward.cost = cost;
  backward.path.assign(path.rbegin(), path.rend());
}

bool TopologicalGraph::hasEdge(int a, int b) const {
  auto it = adjacency_.find(a);
  return it != adjacency_.end() && it->second.contains(b);
}

std::optional<GraphEdge> TopologicalGraph::edge(int from, int to) const {
  auto it = adjacency_.find(from);
  if (it == adjacency_.end()) return std::nullopt;
  auto e = it->second.find(to);
  if (e == it->second.end()) return std::nullopt;
  return e->second;
}

const GraphNode* TopologicalGraph::node(int id) const {
  auto it = nodes_.find(id);
  return it == nodes_.end() ? nullptr : &it->second;
}

GraphNode* TopologicalGraph::mutableNode(int id) {
  auto it = nodes_.find(id);
  return it == nodes_.end() ? nullptr : &it->second;
}

std::vector<int> TopologicalGraph::neighbours(int id) const {
  std::vector<int> out;
  auto it = adjacency_.find(id);
  if (it == adjacency_.end()) return out;
  out.reserve(it->second.size());
  for (const auto& [other, e] : it->second) {
    (void)e;
    out.push_back(other);
  }
  return out;
}

std::vector<int> TopologicalGraph::nodesWithin(const Eigen::Vector3d& p, double radius,
                                               NodeKind kind) const {
  std::vector<std::pair<double, int>> found;
  nodesWithin(p, radius, kind, found);
  std::vector<int> out;
  out.reserve(found.size());
  for (const auto& [d2, id] : found) {
    (void)d2;
    out.push_back(id);
  }
  return out;
}

void TopologicalGraph::nodesWithin(const Eigen::Vector3d& p, double radius, NodeKind kind,
                                   std::vector<std::pair<double, int>>& out) const {
  out.clear();
  const double r2 = radius * radius;
  for (const auto& [id, n] : nodes_) {
    if (n.kind != kind) continue;
    const double d2 = (n.position - p).squaredNorm();
    if (d2 <= r2) out.emplace_back(d2, id);
  }
  std::sort(out.begin(), out.end());  // ties broken by id: deterministic
}

std::vector<int> TopologicalGraph::nodesOfKind(NodeKind kind) const {
  std::vector<int> out;
  nodesOfKind(kind, out);
  return out;
}

void TopologicalGraph::nodesOfKind(NodeKind kind, std::vector<int>& out) const {
  out.clear();
  for (const auto& [id, n] : nodes_) {
    if (n.kind == kind) out.push_back(id);
  }
}

std::optional<int> TopologicalGraph::frontierNodeOfDer(int der_id) const {
  auto it = frontier_of_der_.find(der_id);
  if (it == frontier_of_der_.end()) return std::nullopt;
  return it->second;
}

std::vector<GraphEdge> TopologicalGraph::edges() const {
  std::vector<GraphEdge> out;
  for (const auto& [a, row] : adjacency_) {
    for (const auto& [b, e] : row) {
      if (a < b) out.push_back(e);
    }
  }
  return out;
}

int TopologicalGraph::numNodes(NodeKind kind) const {
  int count = 0;
  for (const auto& [id, n] : nodes_) {
    (void)id;
    if (n.kind == kind) ++count;
  }
  return count;
}

void TopologicalGraph::assign(const TopologicalGraph& other) {
  const auto copy = [](auto& to, const auto& from) { to = from; };
  assignKeepingNodes(nodes_, other.nodes_, copy);
  assignKeepingNodes(adjacency_, other.adjacency_,
                     [&](std::map<int, GraphEdge>& to, const std::map<int, GraphEdge>& from) {
                       assignKeepingNodes(to, from, copy);
                     });
  assignKeepingNodes(frontier_of_der_, other.frontier_of_der_, copy);
  next_id_ = other.next_id_;
}

}  // namespace topex
