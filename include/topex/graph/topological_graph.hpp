#pragma once
// The sparse topological map (paper §IV-B): coverage nodes N_c and frontier nodes N_f joined by
// edges that each carry a traversable path.

#include <Eigen/Core>

#include <map>
#include <optional>
#include <utility>
#include <vector>

namespace topex {

enum class NodeKind { Coverage, Frontier };

struct GraphNode {
  int id = -1;
  NodeKind kind = NodeKind::Coverage;
  // Coverage node: the robot position p it was made at (known traversable).
  // Frontier node: the centroid of its DER's polyhedron.
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::vector<int> polyhedra;  // coverage node: indices into the coverage PolyhedronSet
  int der_id = -1;             // frontier node: the DER it stands for
  double volume = 0.0;         // frontier node: volume of the DER polyhedron, m³

  friend bool operator==(const GraphNode&, const GraphNode&) = default;
};

struct GraphEdge {
  int a = -1;
  int b = -1;
  double cost = 0.0;                       // path length, m
  std::vector<Eigen::Vector3d> path;       // waypoints from node a to node b

  friend bool operator==(const GraphEdge&, const GraphEdge&) = default;
};

class TopologicalGraph {
 public:
  // A graph from its parts (a checkpoint's): the nodes with their ids, each edge once with its
  // path from a to b, and the id the next new node gets. Throws std::invalid_argument when the
  // parts do not make a graph (duplicate or out-of-range ids, an edge to a missing node, two
  // frontier nodes for one DER).
  static TopologicalGraph fromParts(std::vector<GraphNode> nodes, std::vector<GraphEdge> edges,
                                    int next_id);

  int addCoverageNode(const Eigen::Vector3d& position, int polyhedron_index);
  int addFrontierNode(int der_id, const Eigen::Vector3d& centroid, double volume);
  // Removes the node and every edge touching it. No-op for an unknown id.
  void removeNode(int id);
  // Adds or replaces the undirected edge a–b; `path` runs from a to b.
  void addEdge(int a, int b, double cost, std::vector<Eigen::Vector3d> path);
  void removeEdge(int a, int b);
  // Makes a–b the only edge of b (`path` from a to b), as removing every edge of b and then
  // addEdge(a, b, …) would, but keeping the map entries and the path vectors of an a–b edge that
  // was there: re-linking a frontier node to the same coverage node allocates nothing. `path`
  // must not be one of this graph's own.
  void setOnlyEdge(int a, int b, double cost, const std::vector<Eigen::Vector3d>& path);
  bool hasEdge(int a, int b) const;
  // The edge with its path oriented from `from` to the other end; nullopt when absent.
  std::optional<GraphEdge> edge(int from, int to) const;

  const GraphNode* node(int id) const;
  GraphNode* mutableNode(int id);
  std::vector<int> neighbours(int id) const;
  // Nodes of `kind` whose position is within `radius` of p, nearest first.
  std::vector<int> nodesWithin(const Eigen::Vector3d& p, double radius, NodeKind kind) const;
  // The same into `out` (contents replaced, capacity kept) as (squared distance, id) pairs.
  void nodesWithin(const Eigen::Vector3d& p, double radius, NodeKind kind,
                   std::vector<std::pair<double, int>>& out) const;
  std::vector<int> nodesOfKind(NodeKind kind) const;
  void nodesOfKind(NodeKind kind, std::vector<int>& out) const;  // contents replaced
  std::optional<int> frontierNodeOfDer(int der_id) const;

  const std::map<int, GraphNode>& nodes() const { return nodes_; }
  std::vector<GraphEdge> edges() const;  // each undirected edge once
  int numNodes(NodeKind kind) const;
  int nextId() const { return next_id_; }

  // The same nodes, edges (paths point for point) and next id: a stage that publishes copies of
  // the graph sends the last one again when nothing changed, instead of copying it.
  friend bool operator==(const TopologicalGraph&, const TopologicalGraph&) = default;
  // Becomes a copy of `other`, keeping this graph's storage (map nodes, paths) for the nodes and
  // edges both have, so refreshing a snapshot of a graph whose ids did not change allocates
  // nothing.
  void assign(const TopologicalGraph& other);

 private:
  std::map<int, GraphNode> nodes_;
  std::map<int, std::map<int, GraphEdge>> adjacency_;  // adjacency_[a][b], path oriented a → b
  std::map<int, int> frontier_of_der_;
  int next_id_ = 0;
};

}  // namespace topex
