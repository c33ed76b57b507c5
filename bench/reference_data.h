// The reference datasets (tests/testdata/reference/<env>_ppo_10k.csv, or $XRL_REFERENCE_DIR) for
// the micro-benchmarks, read once per environment; exits with the error if one cannot be read.
#ifndef XRL_BENCH_REFERENCE_DATA_H_
#define XRL_BENCH_REFERENCE_DATA_H_

#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "core/data/dataset_io.h"

namespace xrl::bench {

inline const data::Dataset& Reference(const std::string& env_id) {
  static std::map<std::string, data::Dataset>* cache = new std::map<std::string, data::Dataset>();
  auto it = cache->find(env_id);
  if (it == cache->end()) {
    const char* dir = std::getenv("XRL_REFERENCE_DIR");
    const std::string path =
        std::string(dir ? dir : "tests/testdata/reference") + "/" + env_id + "_ppo_10k.csv";
    auto d = data::ReadCsv(path, env_id);
    if (!d.ok()) {
      std::fprintf(stderr, "%s\n", d.status().ToString().c_str());
      std::exit(1);
    }
    it = cache->emplace(env_id, *std::move(d)).first;
  }
  return it->second;
}

}  // namespace xrl::bench

#endif  // XRL_BENCH_REFERENCE_DATA_H_
