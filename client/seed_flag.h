// The --seed flag every verb shares: the same type (uint64) and range everywhere.
#ifndef XRL_CLIENT_SEED_FLAG_H_
#define XRL_CLIENT_SEED_FLAG_H_

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

namespace xrl::client {

// Adds `--seed` to `cmd`, stored in `*seed` (which must outlive parsing), with help text
// "<what> (0..2^64-1)". Any uint64 is accepted; a sign or anything but decimal digits is a usage
// error (CLI11 alone would read "-1" as 2^64-1, and saturate values past 2^64-1).
// `flag` names it ("--tune-seed" for the CMA-ES seed); every seed flag has this type and range.
CLI::Option* AddSeedFlag(CLI::App* cmd, uint64_t* seed, const std::string& what,
                         const std::string& flag = "--seed");

}  // namespace xrl::client

#endif  // XRL_CLIENT_SEED_FLAG_H_
