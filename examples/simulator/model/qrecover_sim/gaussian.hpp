// Seeded standard-normal draws (Marsaglia's polar method): deterministic and allocation-free.
#pragma once

#include <qrecover/random.hpp>

#include <cmath>

namespace qrecover::sim {

/// Draws N(0, 1) from a qrecover generator. Each accepted pair of uniforms yields two values;
/// the second is kept for the next call, so the sequence depends only on the generator's seed.
class GaussianSampler {
public:
  template <class G>
  double operator()(G& gen) noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = 0.0;
    double v = 0.0;
    double s = 0.0;
    do {
      u = 2.0 * uniform01(gen) - 1.0;
      v = 2.0 * uniform01(gen) - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double scale = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * scale;
    has_spare_ = true;
    return u * scale;
  }

  /// Forgets the kept value (call when the generator is reseeded).
  void reset() noexcept { has_spare_ = false; }

private:
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace qrecover::sim
