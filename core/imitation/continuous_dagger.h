// Kept for includes written before the action kinds were merged: DAgger and VIPER for both kinds
// are core/imitation/dagger.h (RunContinuousDagger and its types are declared there).
#ifndef XRL_CORE_IMITATION_CONTINUOUS_DAGGER_H_
#define XRL_CORE_IMITATION_CONTINUOUS_DAGGER_H_

#include "core/imitation/dagger.h"

#endif  // XRL_CORE_IMITATION_CONTINUOUS_DAGGER_H_
