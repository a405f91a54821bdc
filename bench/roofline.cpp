// The machine's ceilings for bench/: double-precision FMA throughput (many
// independent accumulators, so the loop is bound by the FMA units, not by
// latency) and STREAM-triad memory bandwidth, on the OpenMP threads given.
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <vector>

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// 2 flops per FMA; 64 independent chains per thread vectorise to FMA lanes.
double fma_gflops() {
  constexpr int chains = 64;
  constexpr long iterations = 20'000'000;
  double checksum = 0.0;
  const auto start = std::chrono::steady_clock::now();
#pragma omp parallel reduction(+ : checksum)
  {
    alignas(64) double x[chains];
    for (int i = 0; i < chains; ++i) x[i] = 1.0 + 1e-9 * (i + omp_get_thread_num());
    const double a = 0.999999999, b = 1e-9;
    for (long it = 0; it < iterations; ++it)
#pragma omp simd aligned(x : 64)
      for (int i = 0; i < chains; ++i) x[i] = x[i] * a + b;
    for (int i = 0; i < chains; ++i) checksum += x[i];
  }
  const double seconds = seconds_since(start);
  if (checksum == 0.0) fmt::print("");  // keep the loop alive
  return 2.0 * chains * iterations * omp_get_max_threads() / seconds * 1e-9;
}

// STREAM triad a = b + s c, best of five; counts 24 bytes per element as STREAM does.
double triad_gbytes_per_second() {
  const std::size_t n = std::size_t{1} << 25;
  std::vector<double> a(n), b(n, 1.0), c(n, 2.0);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) a[i] = 0.0, b[i] = 1.0, c[i] = 2.0;  // first touch
  double best = 1e30;
  for (int repeat = 0; repeat < 5; ++repeat) {
    const auto start = std::chrono::steady_clock::now();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + 3.0 * c[i];
    best = std::min(best, seconds_since(start));
  }
  if (a[n / 2] != 7.0) fmt::print("triad check failed\n");
  return 24.0 * static_cast<double>(n) / best * 1e-9;
}

}  // namespace

int main() {
  fmt::print("{{\"threads\": {}, \"fma_gflops\": {:.2f}, \"triad_gbytes_per_second\": {:.2f}}}\n",
             omp_get_max_threads(), fma_gflops(), triad_gbytes_per_second());
  return 0;
}
