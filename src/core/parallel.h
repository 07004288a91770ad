// Rows of an image computed on every hardware thread (row y on thread y mod threads): for the
// host-side work whose rows are independent (split_sum.cpp, scene/ground_lit.cpp, the ground
// tiles' rows, the viewer's tone mapping).
#pragma once

#include <algorithm>
#include <thread>
#include <vector>

namespace envlight {

template <class F>
void parallelRows(int rows, F&& row) {
    const int threads = std::clamp(int(std::thread::hardware_concurrency()), 1, std::max(rows, 1));
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t)
        pool.emplace_back([&, t] {
            for (int y = t; y < rows; y += threads) row(y);
        });
    for (int y = 0; y < rows; y += threads) row(y);
    for (std::thread& th : pool) th.join();
}

}  // namespace envlight
