// Region splitting: median cut (Debevec 2005) and variance minimisation (Viriyothai & Debevec
// 2009) over the summed-area tables of sat.h, with the cut search behind a pluggable
// CutEvaluator so that a GPU evaluator can replace the CPU double path.
//
// Rules (the GPU evaluator must follow the same ones; they are pure functions of the box and
// the tables, so speculative or batched evaluation never changes a result):
//
//  Median cut. The cut goes across the angularly longer side. Widths are measured at the box's
//   geometric mid-latitude theta_mid = pi*(y0+y1)/(2H) (not the energy centroid: the axis is then
//   a function of the box alone, the same on every path):
//       width_angle  = (x1-x0) * (2*pi/W) * sin(theta_mid),   height_angle = (y1-y0) * pi/H.
//   axis 0 (cut columns, split x) if width_angle > height_angle, else axis 1 (rows): a tie cuts
//   rows. If the chosen side is 1 pixel long the other axis is cut; a 1x1 box is unsplittable.
//   medianCutAxis() is this rule; a GPU evaluator should call it on the host (in double) rather
//   than re-derive it in float, so near-ties cannot flip the axis. Position: the k in (lo, hi) minimising |E(low) - E(high)|;
//   ties go to the k closest to the middle (least |2k - (lo+hi)|), then to the smaller k. (Not
//   simply "smallest k": a box whose energy is one hot pixel, or zero, has every k tied, and
//   the middle keeps such boxes from being shaved into 1-pixel slivers.)
//
//  Variance. Every position on both axes; cost = max(Var(low), Var(high)) with Var from
//   boxMoments (sat.h). The winner minimises, lexicographically: cost; then "axis is the one
//   medianCutAxis would pick" before the other; then |2k - (lo+hi)|; then k. Zero-energy halves
//   have variance 0 (no NaN), so an empty box is bisected geometrically like median cut does.
//
//  Greedy priority of a leaf: its energy (median) or its variance (variance); ties, then, by
//   energy, by area in pixels, and finally the lower node index (creation order). So a
//   zero-energy leaf is never split while a positive-energy one is splittable, and once only
//   zero-cost leaves remain the largest is split first. 1x1 leaves are never split.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/lights/sat.h"

namespace envlight {

enum class Method { MedianCut, Variance };
enum class Split { Dfs, Greedy };
enum class Centroid { Sphere, ThetaPhi };

// Lower-case names used by the CLI and the exports: "median", "variance"; "dfs", "greedy";
// "sphere", "thetaphi". parse* accept exactly these (and "median-cut"), nullopt otherwise.
const char* methodName(Method m);
const char* splitName(Split s);
const char* centroidName(Centroid c);
std::optional<Method> parseMethod(std::string_view s);
std::optional<Split> parseSplit(std::string_view s);
std::optional<Centroid> parseCentroid(std::string_view s);

struct CutChoice {
    int axis = -1;     // 0: cut columns (split x), 1: cut rows (split y), -1: unsplittable
    int position = 0;  // x (axis 0) or y (axis 1) of the first pixel of the high half
    double cost = 0;   // cutCost of the choice
    bool operator==(const CutChoice&) const = default;
};

// The two halves of cutting b at `position` along `axis`: low = [lo, position), high = [position, hi).
void splitBox(const Box& b, int axis, int position, Box& low, Box& high);
// The median-cut axis rule above (needs only the map size): 0, 1, or -1 for a 1x1 box.
int medianCutAxis(int mapWidth, int mapHeight, const Box& b);
// Number of candidate cuts the rules examine for b (median: along its axis only).
int64_t candidateCount(Method method, int mapWidth, int mapHeight, const Box& b);
// CPU double cost of one candidate, on any axis (median: |E(low) - E(high)|, variance:
// max(Var(low), Var(high))). position must satisfy lo < position < hi; throws otherwise.
double cutCost(const SummedAreaTable& sat, Method method, const Box& b, int axis, int position);

class CutEvaluator {
public:
    virtual ~CutEvaluator() = default;
    // Best cut for each region in `regions` (a batch); same rules as the CPU double path.
    // out is resized to regions.size(); 1x1 regions get axis -1.
    virtual void bestCuts(Method method, const std::vector<Box>& regions, std::vector<CutChoice>& out) = 0;
};

// The reference: an exhaustive scan of the candidates with the O(1) SAT costs above.
class CpuCutEvaluator : public CutEvaluator {
public:
    // The SAT must carry kCutChannels (throws std::logic_error otherwise); it must outlive
    // the evaluator.
    explicit CpuCutEvaluator(const SummedAreaTable& sat);
    void bestCuts(Method method, const std::vector<Box>& regions, std::vector<CutChoice>& out) override;
    CutChoice bestCut(Method method, const Box& region) const;

private:
    const SummedAreaTable& sat_;
};

struct CutStats {
    int evaluatorCalls = 0;
    int64_t regionsEvaluated = 0;
    int64_t candidatesEvaluated = 0;  // sum of candidateCount over the evaluated regions
};

struct PartitionOptions {
    Method method = Method::MedianCut;
    Split split = Split::Dfs;
    // Lights wanted; >= 1; a power of two for Split::Dfs. Any size: nothing is sized by it (greedy
    // stops at one light per pixel, dfs where regions are 1 pixel), so 10^9 costs what the map does.
    int64_t count = 16;
    int batch = 64;  // greedy: leaves whose cuts are evaluated per evaluator call (>= 1)
};

// One node of the split tree. nodes[0] is the whole map; children are created in pairs, low half
// first, so a node's children are `child` and `child + 1`.
struct PartitionNode {
    Box box;
    int parent = -1;
    int child = -1;       // -1: never split
    int depth = 0;
    int splitStep = -1;   // index into Partition::splits when this node was split, else -1
    double priority = 0;  // greedy cost (energy or variance); also filled for dfs
    double energy = 0;    // sum L over the box
    CutChoice cut;        // the evaluated cut (axis -1 if never evaluated or unsplittable)
};

struct Partition {
    int width = 0, height = 0;
    Method method = Method::MedianCut;
    Split split = Split::Dfs;
    int64_t requested = 0;
    // The leaf set for `requested` (or as many as the map yields), in tree order: a depth-first
    // walk from the root visiting the low half before the high half. Leaves tile the map.
    std::vector<Box> leaves;
    bool clamped = false;  // leaves.size() < requested
    std::string warning;   // one line when clamped, e.g. "requested 5000 lights, the map yields at most 512 (one per pixel)"
    std::vector<PartitionNode> nodes;
    // Node indices in the order they were split: greedy order for Split::Greedy, level by level
    // (each level in tree order) for Split::Dfs. Applying the first n-1 splits gives n leaves.
    std::vector<int> splits;
    CutStats stats;
    double totalEnergy = 0;  // sum L of the map (0 for an all-black map)

    int produced() const { return int(leaves.size()); }
    // The leaf set after the first n-1 splits (1 <= n <= splits.size() + 1), in tree order.
    // For a greedy run this is exactly partitionMap's result for count n, so one run with
    // count Nmax serves every N <= Nmax (O(n) per call). Throws std::logic_error.
    std::vector<Box> leavesAtCount(int n) const;
};

// Why `count` lights cannot be asked of `split` (count < 1, or not a power of two for dfs), in
// one line; "" if they can. The CLI reports it as a usage error; partitionMap as a bug.
std::string lightCountProblem(int64_t count, Split split);

// Splits the map into opt.count regions. The SAT must carry kCutChannels. Throws
// std::logic_error (a precondition: callers check lightCountProblem first) for a count that
// lightCountProblem refuses, or batch < 1. Asking for more lights than the map
// yields returns as many as it yields with clamped set: greedy reaches one light per pixel;
// dfs stops where regions become 1x1.
// All-black map: still `count` regions that tile the map (geometric bisection by the tie
// rules), each a zero-power light; totalEnergy == 0 tells the caller.
Partition partitionMap(const SummedAreaTable& sat, const PartitionOptions& opt, CutEvaluator& eval);
Partition partitionMap(const SummedAreaTable& sat, const PartitionOptions& opt);  // CpuCutEvaluator

}  // namespace envlight
