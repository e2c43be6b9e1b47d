#pragma once
// Start-up reservation of a snapshot pool's buffers.

#include "topex_rt/snapshot_pool.hpp"

#include <memory>
#include <vector>

namespace topex::daemon {

// Calls `reserve(buffer)` on every buffer of `pool`, before any is handed out. The pool makes its
// buffers as copies of a prototype, and a copied vector keeps none of the prototype's capacity.
// All are taken at once, so that each call gets a different one.
template <typename T, typename Reserve>
void reserveEach(rt::SnapshotPool<T>& pool, Reserve reserve) {
  std::vector<std::shared_ptr<T>> all;
  all.reserve(pool.buffers());
  while (std::shared_ptr<T> buffer = pool.takeFree()) {
    reserve(*buffer);
    all.push_back(std::move(buffer));
  }
}

}  // namespace topex::daemon
