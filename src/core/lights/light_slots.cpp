#include "core/lights/light_slots.h"

#include <stdexcept>
#include <string>

namespace envlight {

std::vector<Box> slotRegions(const Partition& p, int n) {
    if (p.nodes.empty() || n < 1 || n > maxCount(p))
        throw std::logic_error("slotRegions: n must be in 1.." + std::to_string(maxCount(p)));
    std::vector<int> slotNode(size_t(n), -1);
    std::vector<int> slotOf(p.nodes.size(), -1);
    slotNode[0] = 0;
    slotOf[0] = 0;
    for (int k = 0; k + 1 < n; ++k) {
        const int node = p.splits[size_t(k)];
        const PartitionNode& nd = p.nodes[size_t(node)];
        const int s = slotOf[size_t(node)];
        if (s < 0 || nd.child < 0) throw std::logic_error("slotRegions: split order visits a node before its parent");
        slotNode[size_t(s)] = nd.child;
        slotOf[size_t(nd.child)] = s;
        slotNode[size_t(k + 1)] = nd.child + 1;
        slotOf[size_t(nd.child + 1)] = k + 1;
    }
    std::vector<Box> out;
    out.reserve(size_t(n));
    for (int node : slotNode) out.push_back(p.nodes[size_t(node)].box);
    return out;
}

}  // namespace envlight
