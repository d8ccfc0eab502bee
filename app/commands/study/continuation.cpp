// The neighbours of a study's chains of points (continuation.hpp).
#include "commands/study/continuation.hpp"

namespace felis::app::study {

std::vector<std::vector<std::size_t>> chain_neighbours(std::size_t chains, std::size_t length,
                                                       bool interleaved) {
  const auto index = [&](std::size_t c, std::size_t k) {
    return interleaved ? k * chains + c : c * length + k;
  };
  std::vector<std::vector<std::size_t>> neighbours(chains * length);
  for (std::size_t c = 0; c < chains; ++c) {
    for (std::size_t k = 0; k < length; ++k) {
      std::vector<std::size_t>& list = neighbours[index(c, k)];
      if (k > 0) list.push_back(index(c, k - 1));
      if (k + 1 < length) list.push_back(index(c, k + 1));
    }
  }
  return neighbours;
}

}  // namespace felis::app::study
