// A fixed set of reusable buffers for immutable snapshots handed from one thread to others.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace topex::rt {

/// The owner's thread refreshes a buffer that no reader holds any more and hands it out as
/// shared_ptr<const T>; readers never see a buffer change, since the owner writes one only while
/// its own reference is the only one. Buffers are made at construction; taking one allocates
/// nothing. Threading: takeFree() and the counters' writes on the owner's thread only.
template <typename T>
class SnapshotPool {
 public:
  /// `buffers` copies of `prototype`.
  SnapshotPool(std::size_t buffers, const T& prototype) {
    buffers_.reserve(buffers);
    for (std::size_t i = 0; i < buffers; ++i) buffers_.push_back(std::make_shared<T>(prototype));
  }

  SnapshotPool(const SnapshotPool&) = delete;
  SnapshotPool& operator=(const SnapshotPool&) = delete;

  /// A buffer no reader holds, to refresh and hand out; nullptr when every one is held.
  std::shared_ptr<T> takeFree() {
    for (std::size_t k = 0; k < buffers_.size(); ++k) {
      std::shared_ptr<T>& b = buffers_[(next_ + k) % buffers_.size()];
      if (b.use_count() != 1) continue;
      // use_count() is a relaxed read. Taking and dropping a reference through a weak_ptr is an
      // acquire read-modify-write of the same count, which the readers' releasing decrements
      // came before: their last reads of the buffer happen before the owner's writes to it.
      if (std::weak_ptr<T>(b).lock() == nullptr) continue;
      next_ = (next_ + k + 1) % buffers_.size();
      ++taken_;
      return b;
    }
    ++none_free_;
    return nullptr;
  }

  std::size_t buffers() const { return buffers_.size(); }
  std::uint64_t taken() const { return taken_; }
  std::uint64_t noneFree() const { return none_free_; }  // every buffer was held

 private:
  std::vector<std::shared_ptr<T>> buffers_;
  std::size_t next_ = 0;  // round robin: the buffer taken longest ago is tried first
  std::uint64_t taken_ = 0;
  std::uint64_t none_free_ = 0;
};

}  // namespace topex::rt
