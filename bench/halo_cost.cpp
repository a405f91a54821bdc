// Cost of the halo box test (halo_send_lists): n particles against K rank
// boxes, one thread, for the 1,000-rank model of docs/scaling.md.
//   build/bin/kilonova_halo_cost
#include <chrono>
#include <cstdio>
#include <random>
#include "parallel/halo.hpp"
using namespace kilonova;
int main() {
  const std::size_t n = 262144;
  const int K = 1000;
  Box<3> box;
  for (int i = 0; i < 3; ++i) box.length[i] = 1.0, box.periodic[i] = true;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec<3>> x(n);
  for (auto& p : x)
    for (int i = 0; i < 3; ++i) p[i] = u(rng);
  std::vector<RankExtent<3>> e(K);
  for (auto& r : e) {
    for (int i = 0; i < 3; ++i) {
      r.lo[i] = u(rng) * 0.9;
      r.hi[i] = r.lo[i] + 0.1;
    }
    r.max_h = 0.01;
    r.count = 1;
  }
  const auto periods = box.periods();
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t hits = 0;
  for (int r = 0; r < K; ++r)
    for (std::size_t j = 0; j < n; ++j)
      hits += distance2_to_extent<3>(periods, x[j], e[r]) < 0.03 * 0.03;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%zu x %d tests: %.3f s (%.2f ns per test), hits %zu\n", n, K, s,
              s / (double(n) * K) * 1e9, hits);
}
