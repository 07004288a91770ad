#include "core/scene/shadow_groups.h"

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

std::vector<ShadowGroup> groupLightsForShadows(const std::vector<Light>& lights, const std::vector<double>& radii,
                                               int maxGroups) {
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

    // Seeds.
    const size_t k = size_t(maxGroups);
    std::vector<glm::dvec3> centre;
    std::vector<double> d2(n, INFINITY);
    size_t next = size_t(std::max_element(w.begin(), w.end()) - w.begin());
    while (centre.size() < k) {
        centre.push_back(dir[next]);
        double best = -1;
        for (size_t i = 0; i < n; ++i) {
            const double a = angleBetween(dir[i], centre.back());
            d2[i] = std::min(d2[i], a * a);
            if (w[i] * d2[i] > best) best = w[i] * d2[i], next = i;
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
    // Groups in order of their first member; direction and penumbra from the members. A disk of
    // radius r has RMS angle r / sqrt(2) about its centre, so the group's disk-equivalent radius
    // is sqrt(2) x its members' energy RMS angle: sqrt(sum w (2 angle^2 + r^2) / sum w).
    std::vector<int> slot(k, -1);
    for (size_t i = 0; i < n; ++i) {
        if (slot[group[i]] < 0) {
            slot[group[i]] = int(out.size());
            out.push_back({});
        }
        out[size_t(slot[group[i]])].members.push_back(int(i));
    }
    for (ShadowGroup& g : out) {
        glm::dvec3 sum(0.0);
        double ws = 0;
        for (int i : g.members) sum += w[size_t(i)] * dir[size_t(i)], ws += w[size_t(i)];
        g.direction = glm::length(sum) > 0 ? glm::normalize(sum) : dir[size_t(g.members[0])];
        double spread = 0;
        for (int i : g.members) {
            const double a = angleBetween(dir[size_t(i)], g.direction), r = radius(size_t(i));
            spread += w[size_t(i)] * (2 * a * a + r * r);
        }
        g.angularRadius = std::sqrt(spread / ws);
    }
    return out;
}

}  // namespace envlight
