// Flags of return tuning (distill --method tune) whose range is checked before submitting.
#ifndef XRL_CLIENT_TUNE_FLAGS_H_
#define XRL_CLIENT_TUNE_FLAGS_H_

#include <CLI/CLI.hpp>
#include <cstdint>

namespace xrl::client {

// Adds `--exhaustive-grid T` to `cmd`, stored in `*grid` (which must outlive parsing):
// TuneOptions.exhaustive_grid, the thresholds per feature of the exhaustive depth-2 search that
// gives depth-2 MountainCar-v0 tunes a second start. An integer outside 0 (off) or 4..64 is a
// usage error naming the flag and that range, checked by tune::TuneOptions::Validate (the range's
// one home); a value that is not an int32 is CLI11's conversion error.
CLI::Option* AddExhaustiveGridFlag(CLI::App* cmd, int32_t* grid);

}  // namespace xrl::client

#endif  // XRL_CLIENT_TUNE_FLAGS_H_
