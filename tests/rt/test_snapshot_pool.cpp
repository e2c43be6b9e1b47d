// The snapshot pool hands out only buffers no reader holds, round robin, says when every one is
// held, and a buffer a reader thread drops is the owner's to refill.

#include "topex_rt/snapshot_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

namespace topex::rt {
namespace {

TEST(SnapshotPool, OnlyBuffersNoReaderHoldsAreTaken) {
  SnapshotPool<std::vector<int>> pool(2, std::vector<int>{1, 2, 3});
  EXPECT_EQ(pool.buffers(), 2u);
  std::shared_ptr<const std::vector<int>> a = pool.takeFree();
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(*a, (std::vector<int>{1, 2, 3})) << "each buffer starts as the prototype";
  std::shared_ptr<const std::vector<int>> b = pool.takeFree();
  ASSERT_NE(b, nullptr);
  EXPECT_NE(a, b);
  EXPECT_EQ(pool.takeFree(), nullptr) << "both are held";
  EXPECT_EQ(pool.noneFree(), 1u);
  const std::vector<int>* first = a.get();
  a.reset();
  std::shared_ptr<std::vector<int>> again = pool.takeFree();
  EXPECT_EQ(again.get(), first) << "the buffer its reader dropped";
  EXPECT_EQ(pool.taken(), 3u);
}

TEST(SnapshotPool, TakesTheBufferTakenLongestAgoFirst) {
  SnapshotPool<int> pool(3, 0);
  const int* first = pool.takeFree().get();  // dropped at once: free again
  const int* second = pool.takeFree().get();
  const int* third = pool.takeFree().get();
  EXPECT_NE(first, second);
  EXPECT_NE(second, third);
  EXPECT_EQ(pool.takeFree().get(), first);
}

TEST(SnapshotPool, ABufferAReaderThreadDroppedIsRefilledSafely) {
  // The owner writes a buffer, hands it to the reader thread, which checks it is unchanged
  // while it holds it; the ThreadSanitizer pass runs this.
  SnapshotPool<std::vector<int>> pool(3, std::vector<int>(64, 0));
  std::atomic<std::shared_ptr<const std::vector<int>>*> slot{nullptr};
  std::atomic<bool> done{false};
  std::atomic<int> bad{0};
  std::thread reader([&] {
    while (!done.load(std::memory_order_acquire)) {
      std::shared_ptr<const std::vector<int>>* p = slot.exchange(nullptr, std::memory_order_acq_rel);
      if (p == nullptr) continue;
      const int v = p->get()->front();
      for (int x : **p) bad += (x != v);
      delete p;
    }
  });
  int written = 0;
  for (int round = 1; round <= 2000; ++round) {
    std::shared_ptr<std::vector<int>> b = pool.takeFree();
    if (!b) continue;
    std::fill(b->begin(), b->end(), round);
    ++written;
    auto* handed = new std::shared_ptr<const std::vector<int>>(std::move(b));
    if (auto* old = slot.exchange(handed, std::memory_order_acq_rel)) delete old;
  }
  done.store(true, std::memory_order_release);
  reader.join();
  delete slot.exchange(nullptr);
  EXPECT_EQ(bad.load(), 0) << "a reader saw a buffer change under it";
  EXPECT_GT(written, 100);
}

}  // namespace
}  // namespace topex::rt
