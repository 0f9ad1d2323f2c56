#pragma once
// Who refers to whom in a Part 21 file: one pass over every instance's text, so that a splice can
// tell whether an entity is used by one instance only. No OCCT header.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "step/part21.h"

namespace knotmark::step {

/// Who refers to whom: for every id, the ids of the instances whose parameters name it.
class References {
 public:
  explicit References(const Part21File& file);
  const std::vector<std::uint64_t>& referrers(std::uint64_t id) const noexcept;

 private:
  std::unordered_map<std::uint64_t, std::vector<std::uint64_t>> referrers_;
};

}  // namespace knotmark::step
