// The --snapshots option of the benchmarks that read an `oedo run` output: a comma-separated list
// of snapshot indices, negative ones counted from the end (-1 = the last).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace oedo::bench {

/// Indices in [0, usable), in the order given. `usable` is the snapshot count, or one less where a
/// benchmark needs the snapshot after the one it starts from (bench_newton reads the next pressure).
inline std::vector<int> parse_snapshot_list(const std::string& list, int usable) {
  if (usable <= 0) throw std::runtime_error("--snapshots: the file holds no usable snapshot");
  std::vector<int> out;
  std::size_t begin = 0;
  while (begin <= list.size()) {
    const std::size_t end = std::min(list.find(',', begin), list.size());
    const std::string item = list.substr(begin, end - begin);
    std::size_t used = 0;
    int k = 0;
    try {
      k = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size())
      throw std::runtime_error("--snapshots: '" + item + "' is not an integer");
    const int index = k < 0 ? k + usable : k;
    if (index < 0 || index >= usable)
      throw std::runtime_error("--snapshots: " + item + " is not in [" + std::to_string(-usable) + ", " +
                               std::to_string(usable - 1) + "] (" + std::to_string(usable) + " usable snapshots)");
    out.push_back(index);
    begin = end + 1;
  }
  return out;
}

}  // namespace oedo::bench
