// The tuning set's sweep of the improved method's leg-consistency rules against the
// simulator's outliers inside the detection region (subjects P1, P2, P4, seeds 1-3, four
// scenarios, 120 s each; minutes): the figures of docs/improved-method.md "Outliers inside the
// detection region". Usage: sim_fusion_outlier_sweep [max_tag_residual_px]  (default 0, off).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "outlier_tally.hpp"

int main(int argc, char** argv) {
  using namespace canefollow::sim::testing;
  double max_tag_residual_px = 0.0;
  if (argc > 1) {
    char* end = nullptr;
    max_tag_residual_px = std::strtod(argv[1], &end);
    if (end == argv[1] || *end != '\0' || !(max_tag_residual_px >= 0.0)) {
      std::fprintf(stderr, "max_tag_residual_px: '%s' is not a number >= 0\n", argv[1]);
      return 2;
    }
  }
  const std::vector<Variant> variants = variants_off_on(max_tag_residual_px);
  std::vector<Tally> sum(variants.size());
  for (const char* sc : {"person-stops", "stop-and-go", "paper-path", "walk"}) {
    for (const char* subject : {"P1", "P2", "P4"}) {
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const std::vector<Tally> t = run_trial(sc, subject, seed, 120.0, variants);
        for (std::size_t v = 0; v < variants.size(); ++v) {
          for (std::size_t k = 0; k < 3; ++k) {
            sum[v].candidates[k] += t[v].candidates[k];
            sum[v].reached[k] += t[v].reached[k];
          }
          sum[v].true_used += t[v].true_used;
          sum[v].true_dropped += t[v].true_dropped;
        }
      }
    }
  }
  print("tuning set", variants, sum);
  return 0;
}
