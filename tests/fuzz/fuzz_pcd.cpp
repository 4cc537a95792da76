// SPDX-License-Identifier: BSD-3-Clause
// The .pcd reader on any file: it reads it or throws std::runtime_error naming the file.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "layerscan/pcd_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/layerscan_fuzz_" + std::to_string(getpid()) + ".pcd";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    const auto cloud = layerscan::read_pcd(path);
    if (cloud.xyz.size() != 3 * static_cast<std::size_t>(cloud.width) * static_cast<std::size_t>(cloud.height))
      std::abort();
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find(path) == std::string::npos) std::abort();  // names the file
  }
  return 0;
}
