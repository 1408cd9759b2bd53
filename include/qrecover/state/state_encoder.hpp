// State encoders: from an Observation to a table row (the concept qrecover::StateEncoder), with
// the combined angle binned by a qrecover::Binner.
#pragma once

#include "qrecover/concepts.hpp"
#include "qrecover/dimension.hpp"
#include "qrecover/state/edge_binner.hpp"
#include "qrecover/state/observation.hpp"
#include "qrecover/state/product_binner.hpp"

#include <cstddef>
#include <type_traits>
#include <utility>

namespace qrecover {

/// The seed's state: the bin of the combined angle alone.
template <QRECOVER_CONCEPT(Binner) AngleBinner = SeedBinner>
class AngleState {
public:
  static constexpr int static_states = AngleBinner::static_bins;

  explicit AngleState(AngleBinner binner = default_binner()) : binner_(std::move(binner)) {}

  std::size_t state_count() const noexcept { return binner_.bin_count(); }
  std::size_t angle_bin_count() const noexcept { return binner_.bin_count(); }
  EncodedState encode(const Observation& obs) const {
    const std::size_t bin = binner_.bin(obs.combined_angle);
    return {bin, bin};
  }
  const AngleBinner& binner() const noexcept { return binner_; }

private:
  static AngleBinner default_binner() {
    if constexpr (std::is_same_v<AngleBinner, SeedBinner>) {
      return seed_binner();
    } else {
      return AngleBinner{};
    }
  }
  AngleBinner binner_;
};

/// The combined-angle bin crossed with the previous action: with actuation latency the angle
/// alone is not Markov, the command still in flight is part of the state.
template <QRECOVER_CONCEPT(Binner) AngleBinner = SeedBinner, int Actions = Dynamic>
class AngleAndPreviousActionState {
public:
  using Product = ProductBinner<AngleBinner, IndexDimension<Actions>>;
  static constexpr int static_states = Product::static_bins;

  AngleAndPreviousActionState(AngleBinner binner, std::size_t action_count)
      : product_(std::move(binner), IndexDimension<Actions>(action_count)) {}

  std::size_t state_count() const noexcept { return product_.bin_count(); }
  std::size_t angle_bin_count() const noexcept { return product_.outer().bin_count(); }
  EncodedState encode(const Observation& obs) const {
    const std::size_t angle_bin = product_.outer().bin(obs.combined_angle);
    return {angle_bin * product_.inner().bin_count() + product_.inner().bin(obs.previous_action),
            angle_bin};
  }
  const Product& binner() const noexcept { return product_; }

private:
  Product product_;
};

}  // namespace qrecover
