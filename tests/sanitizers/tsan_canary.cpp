// The ThreadSanitizer setup's own check (scripts/sanitize.sh tsan): with libomp, Archer and the
// suppressions used for dibble, an unsynchronised sum over two OpenMP threads must be reported
// and a reduction must not. A "clean" TSan run means something only if this is.
#include <cstdio>

int main() {
  double racy = 0, reduced = 0;
#pragma omp parallel for num_threads(2)
  for (int i = 0; i < 100000; ++i) racy += i;  // the race TSan must see
#pragma omp parallel for num_threads(2) reduction(+ : reduced)
  for (int i = 0; i < 100000; ++i) reduced += i;  // synchronised by OpenMP: no report
  std::printf("%g %g\n", racy, reduced);
}
