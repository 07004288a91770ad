#include "core/lights/cuts.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>
#include <stdexcept>

#include "core/frame.h"

namespace envlight {

const char* methodName(Method m) { return m == Method::MedianCut ? "median" : "variance"; }
const char* splitName(Split s) { return s == Split::Dfs ? "dfs" : "greedy"; }
const char* centroidName(Centroid c) { return c == Centroid::Sphere ? "sphere" : "thetaphi"; }

std::optional<Method> parseMethod(std::string_view s) {
    if (s == "median" || s == "median-cut") return Method::MedianCut;
    if (s == "variance") return Method::Variance;
    return std::nullopt;
}
std::optional<Split> parseSplit(std::string_view s) {
    if (s == "dfs") return Split::Dfs;
    if (s == "greedy") return Split::Greedy;
    return std::nullopt;
}
std::optional<Centroid> parseCentroid(std::string_view s) {
    if (s == "sphere") return Centroid::Sphere;
    if (s == "thetaphi") return Centroid::ThetaPhi;
    return std::nullopt;
}

void splitBox(const Box& b, int axis, int position, Box& low, Box& high) {
    low = b;
    high = b;
    if (axis == 0) {
        low.x1 = position;
        high.x0 = position;
    } else {
        low.y1 = position;
        high.y0 = position;
    }
}

int medianCutAxis(int mapWidth, int mapHeight, const Box& b) {
    const int w = b.width(), h = b.height();
    if (w <= 1 && h <= 1) return -1;
    if (w <= 1) return 1;
    if (h <= 1) return 0;
    // Lengths as arcs on the sphere: a row of the box at colatitude theta is a circle of
    // radius sin(theta), so w columns span w * (2*pi/W) * sin(theta) radians there.
    const double thetaMid = kPi * double(b.y0 + b.y1) / (2.0 * mapHeight);
    const double widthAngle = double(w) * (kTwoPi / mapWidth) * std::sin(thetaMid);
    const double heightAngle = double(h) * kPi / mapHeight;
    return widthAngle > heightAngle ? 0 : 1;
}

int64_t candidateCount(Method method, int mapWidth, int mapHeight, const Box& b) {
    if (b.area() <= 1) return 0;
    if (method == Method::Variance) return int64_t(b.width() - 1) + int64_t(b.height() - 1);
    return medianCutAxis(mapWidth, mapHeight, b) == 0 ? b.width() - 1 : b.height() - 1;
}

namespace {

void axisRange(const Box& b, int axis, int& lo, int& hi) {
    lo = axis == 0 ? b.x0 : b.y0;
    hi = axis == 0 ? b.x1 : b.y1;
}

// |E(low) - E(high)|, each half from its own four lookups (not E - E(low)), so the cost is
// symmetric under mirroring the box.
double medianCost(const SummedAreaTable& sat, const Box& b, int axis, int k) {
    Box low, high;
    splitBox(b, axis, k, low, high);
    return std::fabs(sat.boxSum(SAT_L, low) - sat.boxSum(SAT_L, high));
}

double varianceCost(const SummedAreaTable& sat, const Box& b, int axis, int k) {
    Box low, high;
    splitBox(b, axis, k, low, high);
    return std::max(boxMoments(sat, low).variance, boxMoments(sat, high).variance);
}

// The lexicographic tie key of the header: (cost, axis rank, distance to the middle, k).
struct Candidate {
    double cost;
    int axisRank;
    int64_t centreDistance;
    int position;
    int axis;
    bool betterThan(const Candidate& o) const {
        if (cost != o.cost) return cost < o.cost;
        if (axisRank != o.axisRank) return axisRank < o.axisRank;
        if (centreDistance != o.centreDistance) return centreDistance < o.centreDistance;
        return position < o.position;
    }
};

void requireCutChannels(const SummedAreaTable& sat) {
    if ((sat.channels() & kCutChannels) != kCutChannels)
        throw std::logic_error("cut evaluation needs the SAT's L and moment channels (kCutChannels)");
}

}  // namespace

double cutCost(const SummedAreaTable& sat, Method method, const Box& b, int axis, int position) {
    if (axis != 0 && axis != 1) throw std::logic_error("cutCost: axis must be 0 or 1");
    int lo, hi;
    axisRange(b, axis, lo, hi);
    if (!(lo < position && position < hi)) throw std::logic_error("cutCost: position outside the box");
    return method == Method::MedianCut ? medianCost(sat, b, axis, position) : varianceCost(sat, b, axis, position);
}

CpuCutEvaluator::CpuCutEvaluator(const SummedAreaTable& sat) : sat_(sat) { requireCutChannels(sat); }

CutChoice CpuCutEvaluator::bestCut(Method method, const Box& b) const {
    const int preferred = medianCutAxis(sat_.width(), sat_.height(), b);
    if (preferred < 0) return {};
    bool found = false;
    Candidate best{};
    auto scanAxis = [&](int axis) {
        int lo, hi;
        axisRange(b, axis, lo, hi);
        for (int k = lo + 1; k < hi; ++k) {
            const double c = method == Method::MedianCut ? medianCost(sat_, b, axis, k) : varianceCost(sat_, b, axis, k);
            const Candidate cand{c, axis == preferred ? 0 : 1, std::abs(2 * int64_t(k) - lo - hi), k, axis};
            if (!found || cand.betterThan(best)) {
                best = cand;
                found = true;
            }
        }
    };
    scanAxis(preferred);
    if (method == Method::Variance) scanAxis(1 - preferred);
    if (!found) return {};
    return {best.axis, best.position, best.cost};
}

void CpuCutEvaluator::bestCuts(Method method, const std::vector<Box>& regions, std::vector<CutChoice>& out) {
    out.resize(regions.size());
    for (size_t i = 0; i < regions.size(); ++i) out[i] = bestCut(method, regions[i]);
}

// --------------------------------------------------------------------------------------------

std::vector<Box> Partition::leavesAtCount(int n) const {
    if (nodes.empty() || n < 1 || n > int(splits.size()) + 1)
        throw std::logic_error("leavesAtCount: n must be in 1.." + std::to_string(splits.size() + 1));
    // A node is internal in the n-leaf set iff it was among the first n-1 splits.
    std::vector<Box> out;
    out.reserve(size_t(n));
    std::vector<int> stack{0};
    while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        const PartitionNode& nd = nodes[size_t(i)];
        if (nd.splitStep >= 0 && nd.splitStep < n - 1) {
            stack.push_back(nd.child + 1);  // high half popped after the low half
            stack.push_back(nd.child);
        } else {
            out.push_back(nd.box);
        }
    }
    return out;
}

namespace {

class Builder {
public:
    Builder(const SummedAreaTable& sat, const PartitionOptions& opt, CutEvaluator& eval)
        : sat_(sat), opt_(opt), eval_(eval) {
        p_.width = sat.width();
        p_.height = sat.height();
        p_.method = opt.method;
        p_.split = opt.split;
        p_.requested = opt.count;
        p_.totalEnergy = std::max(0.0, sat.total(SAT_L));
        addNode(Box{0, 0, sat.width(), sat.height()}, -1, 0);
    }

    Partition run() {
        if (opt_.split == Split::Dfs)
            runDfs();
        else
            runGreedy();
        p_.leaves = p_.leavesAtCount(int(p_.splits.size()) + 1);
        p_.clamped = p_.produced() < opt_.count;
        if (p_.clamped) {
            const std::string req = "requested " + std::to_string(opt_.count) + " lights, ";
            if (opt_.split == Split::Greedy)
                p_.warning = req + "the map yields at most " + std::to_string(p_.produced()) + " (one per pixel)";
            else
                p_.warning = req + "the dfs split yields " + std::to_string(p_.produced()) +
                             " (regions of 1 pixel cannot be split)";
        }
        return std::move(p_);
    }

private:
    int addNode(const Box& b, int parent, int depth) {
        PartitionNode nd;
        nd.box = b;
        nd.parent = parent;
        nd.depth = depth;
        if (opt_.method == Method::MedianCut) {
            nd.energy = std::max(0.0, sat_.boxSum(SAT_L, b));
            nd.priority = nd.energy;
        } else {
            const BoxMoments m = boxMoments(sat_, b);
            nd.energy = m.energy;
            nd.priority = m.variance;
        }
        // A NaN would break the strict weak ordering of the greedy queue.
        if (!(nd.priority >= 0)) nd.priority = 0;
        if (!(nd.energy >= 0)) nd.energy = 0;
        p_.nodes.push_back(nd);
        return int(p_.nodes.size()) - 1;
    }

    void evaluate(const std::vector<int>& idx) {
        std::vector<Box> boxes;
        boxes.reserve(idx.size());
        for (int i : idx) boxes.push_back(p_.nodes[size_t(i)].box);
        std::vector<CutChoice> cuts;
        eval_.bestCuts(opt_.method, boxes, cuts);
        if (cuts.size() != boxes.size()) throw std::logic_error("CutEvaluator returned the wrong number of cuts");
        ++p_.stats.evaluatorCalls;
        p_.stats.regionsEvaluated += int64_t(boxes.size());
        for (size_t j = 0; j < idx.size(); ++j) {
            p_.stats.candidatesEvaluated += candidateCount(opt_.method, p_.width, p_.height, boxes[j]);
            p_.nodes[size_t(idx[j])].cut = cuts[j];
        }
    }

    // Applies node i's evaluated cut; returns false if the cut is unusable.
    bool apply(int i) {
        const CutChoice c = p_.nodes[size_t(i)].cut;
        const Box b = p_.nodes[size_t(i)].box;
        int lo = 0, hi = 0;
        if (c.axis == 0 || c.axis == 1) axisRange(b, c.axis, lo, hi);
        if (!(c.axis == 0 || c.axis == 1) || !(lo < c.position && c.position < hi)) return false;
        Box low, high;
        splitBox(b, c.axis, c.position, low, high);
        const int depth = p_.nodes[size_t(i)].depth + 1;
        const int a = addNode(low, i, depth);
        addNode(high, i, depth);
        p_.nodes[size_t(i)].child = a;
        p_.nodes[size_t(i)].splitStep = int(p_.splits.size());
        p_.splits.push_back(i);
        return true;
    }

    // Depth-first recursion to depth log2(count), evaluated one whole level per evaluator call:
    // a node's cut does not depend on its siblings, so level order gives the same tree.
    void runDfs() {
        int depth = 0;
        while ((int64_t(1) << depth) < opt_.count) ++depth;
        std::vector<int> level{0};
        for (int d = 0; d < depth && !level.empty(); ++d) {
            std::vector<int> splittable;
            for (int i : level)
                if (p_.nodes[size_t(i)].box.area() >= 2) splittable.push_back(i);
            if (splittable.empty()) break;
            evaluate(splittable);
            std::vector<int> next;
            for (int i : splittable)
                if (apply(i)) {
                    next.push_back(p_.nodes[size_t(i)].child);
                    next.push_back(p_.nodes[size_t(i)].child + 1);
                }
            level = std::move(next);
        }
    }

    struct ByPriority {
        const std::vector<PartitionNode>* nodes;
        bool operator()(int a, int b) const {
            const PartitionNode& x = (*nodes)[size_t(a)];
            const PartitionNode& y = (*nodes)[size_t(b)];
            if (x.priority != y.priority) return x.priority > y.priority;
            if (x.energy != y.energy) return x.energy > y.energy;
            if (x.box.area() != y.box.area()) return x.box.area() > y.box.area();
            return a < b;
        }
    };

    // Always split the leaf of highest priority. Cuts are evaluated lazily: when the top leaf
    // has none, the `batch` highest-priority unevaluated leaves are evaluated in one call. The
    // extra ones are speculative; a leaf's cut is a pure function of the leaf, so this only
    // changes how many regions are evaluated, never the result.
    void runGreedy() {
        // Comparators hold a pointer to the node vector, which grows; they read through it on
        // every comparison, so reallocation is harmless.
        const ByPriority cmp{&p_.nodes};
        std::set<int, ByPriority> pending(cmp), ready(cmp);
        if (p_.nodes[0].box.area() >= 2) pending.insert(0);
        int leaves = 1;
        while (leaves < opt_.count && (!pending.empty() || !ready.empty())) {
            const bool topPending = !pending.empty() && (ready.empty() || cmp(*pending.begin(), *ready.begin()));
            if (topPending) {
                std::vector<int> batch;
                while (!pending.empty() && int(batch.size()) < opt_.batch) {
                    batch.push_back(*pending.begin());
                    pending.erase(pending.begin());
                }
                evaluate(batch);
                for (int i : batch) ready.insert(i);
                continue;
            }
            const int i = *ready.begin();
            ready.erase(ready.begin());
            if (!apply(i)) continue;  // an evaluator calling it unsplittable: it stays a leaf
            ++leaves;
            const int a = p_.nodes[size_t(i)].child;
            for (int c : {a, a + 1})
                if (p_.nodes[size_t(c)].box.area() >= 2) pending.insert(c);
        }
    }

    const SummedAreaTable& sat_;
    const PartitionOptions& opt_;
    CutEvaluator& eval_;
    Partition p_;
};

}  // namespace

std::string lightCountProblem(int64_t count, Split split) {
    if (count < 1) return "the light count must be >= 1 (got " + std::to_string(count) + ")";
    if (split == Split::Dfs && (count & (count - 1)) != 0) {
        int64_t lower = 1;
        while (lower <= count / 2) lower *= 2;
        const std::string higher = lower <= INT64_MAX / 2 ? " or " + std::to_string(lower * 2) : "";
        return "the dfs split gives 2^k lights; " + std::to_string(count) + " is not a power of two (use " +
               std::to_string(lower) + higher + ", or the greedy split for any count)";
    }
    return "";
}

Partition partitionMap(const SummedAreaTable& sat, const PartitionOptions& opt, CutEvaluator& eval) {
    if (const std::string why = lightCountProblem(opt.count, opt.split); !why.empty()) throw std::logic_error(why);
    if (opt.batch < 1) throw std::logic_error("batch must be >= 1");
    requireCutChannels(sat);
    return Builder(sat, opt, eval).run();
}

Partition partitionMap(const SummedAreaTable& sat, const PartitionOptions& opt) {
    if (opt.count < 1) throw std::logic_error(lightCountProblem(opt.count, opt.split));
    CpuCutEvaluator eval(sat);
    return partitionMap(sat, opt, eval);
}

}  // namespace envlight
