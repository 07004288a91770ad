#include "core/render/shadow_groups.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <glm/geometric.hpp>

namespace envlight {

namespace {

double angleBetween(const glm::dvec3& a, const glm::dvec3& b) {
    // atan2 of |a x b| and a.b: accurate for the small angles between neighbours (acos is not).
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

}  // namespace

CombinedSource combineSources(const std::vector<glm::dvec3>& directions, const std::vector<double>& weights,
                              const std::vector<double>& radii) {
    if (directions.empty() || weights.size() != directions.size() || radii.size() != directions.size())
        throw std::logic_error("combined source: one weight and radius per direction, at least one");
    glm::dvec3 sum(0.0);
    double ws = 0;
    for (size_t i = 0; i < directions.size(); ++i) sum += weights[i] * directions[i], ws += weights[i];
    CombinedSource c;
    c.direction = glm::length(sum) > 0 ? glm::normalize(sum) : directions[0];
    double spread = 0;
    for (size_t i = 0; i < directions.size(); ++i) {
        const double a = angleBetween(directions[i], c.direction);
        spread += weights[i] * (2 * a * a + radii[i] * radii[i]);
    }
    c.angularRadius = std::sqrt(spread / ws);
    return c;
}

std::vector<ShadowGroup> groupLightsForShadows(const std::vector<Light>& lights, const std::vector<double>& radii,
                                               int maxGroups, ShadowGroupSeeding seeding) {
    if (maxGroups < 1) throw std::logic_error("shadow groups: need at least one group");
    if (!radii.empty() && radii.size() != lights.size())
        throw std::logic_error("shadow groups: one radius per light");
    const size_t n = lights.size();
    auto radius = [&](size_t i) { return radii.empty() ? 0.0 : radii[i]; };
    std::vector<glm::dvec3> dir(n);
    for (size_t i = 0; i < n; ++i) dir[i] = glm::normalize(lights[i].direction);
    std::vector<ShadowGroup> out;
    if (n <= size_t(maxGroups)) {
        for (size_t i = 0; i < n; ++i) out.push_back({dir[i], radius(i), {int(i)}});
        return out;
    }
    // Weights: luminance; a set without energy groups by direction alone.
    std::vector<double> w(n);
    double total = 0;
    for (size_t i = 0; i < n; ++i) total += (w[i] = std::max(lights[i].luminance, 0.0));
    if (!(total > 0)) std::fill(w.begin(), w.end(), 1.0);
    for (size_t i = 0; i < n; ++i) w[i] += 1e-12 * (total > 0 ? total : 1.0);  // no light is weightless

    // Seeds, drawn by s_i d_i^2 (ShadowGroupSeeding).
    const size_t k = size_t(maxGroups);
    std::vector<double> seedWeight(w);
    if (seeding == ShadowGroupSeeding::EnergySquared)
        for (double& s : seedWeight) s *= s;
    std::vector<glm::dvec3> centre;
    std::vector<double> d2(n, INFINITY);
    size_t next = size_t(std::max_element(w.begin(), w.end()) - w.begin());
    while (centre.size() < k) {
        centre.push_back(dir[next]);
        double best = -1;
        for (size_t i = 0; i < n; ++i) {
            const double a = angleBetween(dir[i], centre.back());
            d2[i] = std::min(d2[i], a * a);
            if (seedWeight[i] * d2[i] > best) best = seedWeight[i] * d2[i], next = i;
        }
    }
    // Lloyd iterations: assign to the nearest centre, move each centre to its members' weighted
    // mean direction; stop when no light changes group.
    std::vector<size_t> group(n, 0);
    for (int iter = 0; iter < 32; ++iter) {
        bool changed = false;
        for (size_t i = 0; i < n; ++i) {
            size_t g = 0;
            double bestDot = -2;
            for (size_t c = 0; c < k; ++c) {
                const double d = glm::dot(dir[i], centre[c]);
                if (d > bestDot) bestDot = d, g = c;
            }
            changed |= iter == 0 || g != group[i];
            group[i] = g;
        }
        if (!changed) break;
        std::vector<glm::dvec3> sum(k, glm::dvec3(0.0));
        for (size_t i = 0; i < n; ++i) sum[group[i]] += w[i] * dir[i];
        for (size_t c = 0; c < k; ++c)
            if (glm::length(sum[c]) > 0) centre[c] = glm::normalize(sum[c]);  // empty: stays put
    }
    // Groups in order of their first member; direction and penumbra from the members
    // (combineSources).
    std::vector<int> slot(k, -1);
    for (size_t i = 0; i < n; ++i) {
        if (slot[group[i]] < 0) {
            slot[group[i]] = int(out.size());
            out.push_back({});
        }
        out[size_t(slot[group[i]])].members.push_back(int(i));
    }
    for (ShadowGroup& g : out) {
        std::vector<glm::dvec3> d;
        std::vector<double> gw, r;
        for (int i : g.members) d.push_back(dir[size_t(i)]), gw.push_back(w[size_t(i)]), r.push_back(radius(size_t(i)));
        const CombinedSource c = combineSources(d, gw, r);
        g.direction = c.direction;
        g.angularRadius = c.angularRadius;
    }
    return out;
}

}  // namespace envlight
