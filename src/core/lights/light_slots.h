// Nested light sets in a stable order, so the renderer can keep shadow maps across slider moves.
//
// Partition::leavesAtCount(n) lists the leaves in tree order, where one more split shifts every
// later light by one position. Here each region keeps its position ("slot") for as long as it
// exists: the root is slot 0, and split k (0-based, in the partition's split order) puts the
// low half in the slot of the node it splits and the high half in the new slot k + 1. So the set
// for n + 1 is the set for n with exactly one slot changed and slot n appended, and going from
// n to m touches |n - m| + (number of split parents) slots, never the rest. Works for greedy and
// dfs partitions alike (dfs splits level by level, so 2^k slots are a full level).
#pragma once

#include <vector>

#include "core/lights/cuts.h"

namespace envlight {

// The n-region set of `p` in slot order (1 <= n <= maxCount(p)); as a set it equals
// p.leavesAtCount(n). Throws std::logic_error outside that range.
std::vector<Box> slotRegions(const Partition& p, int n);
inline int maxCount(const Partition& p) { return int(p.splits.size()) + 1; }

}  // namespace envlight
