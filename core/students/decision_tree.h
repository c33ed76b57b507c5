// Forwarding header: DecisionTree is Tree<rl::Discrete>, declared in core/students/tree.h.
// Kept only for core/export/onnx_export.h, which another change owns; new code includes tree.h.
#ifndef XRL_CORE_STUDENTS_DECISION_TREE_H_
#define XRL_CORE_STUDENTS_DECISION_TREE_H_

#include "core/students/tree.h"

#endif  // XRL_CORE_STUDENTS_DECISION_TREE_H_
