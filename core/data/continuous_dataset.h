// The continuous-action dataset is DatasetOf<rl::Box> (ContinuousDataset), in dataset.h; this
// header is kept so that its includers need no edit.
#ifndef XRL_CORE_DATA_CONTINUOUS_DATASET_H_
#define XRL_CORE_DATA_CONTINUOUS_DATASET_H_

#include "core/data/dataset.h"

#endif  // XRL_CORE_DATA_CONTINUOUS_DATASET_H_
