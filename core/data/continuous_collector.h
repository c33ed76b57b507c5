// Continuous-action collection is Collect<rl::Box> (and the CollectContinuous forwarder), in
// collector.h; this header is kept so that its includers need no edit.
#ifndef XRL_CORE_DATA_CONTINUOUS_COLLECTOR_H_
#define XRL_CORE_DATA_CONTINUOUS_COLLECTOR_H_

#include "core/data/collector.h"

#endif  // XRL_CORE_DATA_CONTINUOUS_COLLECTOR_H_
