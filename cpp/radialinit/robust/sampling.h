// Seeded uniform sampling of distinct indices for RANSAC-type loops.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace radialinit {

class RandomSampler {
 public:
  explicit RandomSampler(std::uint64_t seed) : rng_(seed) {}

  // k distinct indices out of [0, n), in random order (rejection; k << n in practice).
  void draw(int n, int k, std::vector<int>* out) {
    out->clear();
    while (static_cast<int>(out->size()) < k) {
      const int i = static_cast<int>(rng_() % static_cast<std::uint64_t>(n));
      bool fresh = true;
      for (int j : *out) fresh = fresh && (j != i);
      if (fresh) out->push_back(i);
    }
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace radialinit
