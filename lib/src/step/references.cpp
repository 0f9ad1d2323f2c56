#include "step/references.h"

#include <string>

namespace knotmark::step {

References::References(const Part21File& file) {
  const std::string& s = file.bytes();
  for (const InstanceRecord& inst : file.instances()) {
    std::uint64_t last = 0;
    for (std::size_t i = inst.body.begin; i < inst.body.end; ++i) {
      const char c = s[i];
      if (c == '\'') {  // strings: '' is an escaped quote
        for (++i; i < inst.body.end; ++i)
          if (s[i] == '\'') {
            if (i + 1 < inst.body.end && s[i + 1] == '\'') ++i;
            else break;
          }
      } else if (c == '/' && i + 1 < inst.body.end && s[i + 1] == '*') {
        const std::size_t close = s.find("*/", i + 2);
        i = close == std::string::npos ? inst.body.end : close + 1;
      } else if (c == '#') {
        std::uint64_t id = 0;
        std::size_t j = i + 1;
        for (; j < inst.body.end && s[j] >= '0' && s[j] <= '9'; ++j) id = id * 10 + std::uint64_t(s[j] - '0');
        if (j > i + 1 && id != last) {
          auto& list = referrers_[id];
          if (list.empty() || list.back() != inst.id) list.push_back(inst.id);
          last = id;
        }
        i = j - 1;
      }
    }
  }
}

const std::vector<std::uint64_t>& References::referrers(std::uint64_t id) const noexcept {
  static const std::vector<std::uint64_t> none;
  const auto it = referrers_.find(id);
  return it == referrers_.end() ? none : it->second;
}

}  // namespace knotmark::step
