#pragma once
// Copy-assignment of a std::map that keeps the target's nodes for the keys both maps have, so a
// snapshot refreshed from a live structure whose keys did not change allocates nothing.

#include <iterator>
#include <map>

namespace topex {

// Makes `dst` hold `src`'s keys: nodes of keys only `dst` has are freed, keys only `src` has get
// new nodes (copies), and for the keys in both `assign(dst_value, src_value)` is called, which
// can keep the value's own storage (a vector's copy-assignment reuses its capacity; std::map's
// own copy-assignment rebuilds every value).
template <typename K, typename V, typename Compare, typename Alloc, typename Assign>
void assignKeepingNodes(std::map<K, V, Compare, Alloc>& dst, const std::map<K, V, Compare, Alloc>& src,
                        Assign assign) {
  const Compare less = dst.key_comp();
  auto d = dst.begin();
  for (const auto& [key, value] : src) {
    while (d != dst.end() && less(d->first, key)) d = dst.erase(d);
    if (d != dst.end() && !less(key, d->first)) {
      assign(d->second, value);
      ++d;
    } else {
      d = std::next(dst.emplace_hint(d, key, value));
    }
  }
  dst.erase(d, dst.end());
}

}  // namespace topex
