#include "core/lights/nnls.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <random>

namespace envlight {
namespace {

struct Problem {
    Eigen::MatrixXd G;
    Eigen::VectorXd h;
};

// G = A^T A, h = A^T b for a random m x n A and b (A with a positive bias so columns overlap).
Problem randomProblem(int m, int n, unsigned seed, double bShift) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> nd;
    Eigen::MatrixXd A(m, n);
    Eigen::VectorXd b(m);
    for (int i = 0; i < m; ++i) {
        for (int j = 0; j < n; ++j) A(i, j) = nd(rng) + 0.5;
        b(i) = nd(rng) + bShift;
    }
    return {A.transpose() * A, A.transpose() * b};
}

double objective(const Problem& p, const Eigen::VectorXd& x) { return 0.5 * x.dot(p.G * x) - p.h.dot(x); }

// The exact minimiser by enumeration: the problem is convex, so the best of the feasible
// passive-set solutions (every subset's unconstrained minimiser that is >= 0) is the optimum.
Eigen::VectorXd bruteForce(const Problem& p) {
    const int n = int(p.h.size());
    Eigen::VectorXd best = Eigen::VectorXd::Zero(n);
    double bestF = 0;
    for (int mask = 1; mask < (1 << n); ++mask) {
        std::vector<Eigen::Index> P;
        for (int j = 0; j < n; ++j)
            if (mask >> j & 1) P.push_back(j);
        const Eigen::MatrixXd Gpp = p.G(P, P);
        const Eigen::VectorXd z = Gpp.llt().solve(Eigen::VectorXd(p.h(P)));
        if (z.minCoeff() < 0) continue;
        Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
        for (size_t i = 0; i < P.size(); ++i) x(P[i]) = z(Eigen::Index(i));
        if (objective(p, x) < bestF) bestF = objective(p, x), best = x;
    }
    return best;
}

TEST(Nnls, matchesTheEnumeratedOptimumOnRandomProblemsWithActiveConstraints) {
    int withZeros = 0;
    for (unsigned seed = 1; seed <= 40; ++seed) {
        const Problem p = randomProblem(20, 7, seed, seed % 2 ? 0.0 : -0.5);
        const Eigen::VectorXd ones = Eigen::VectorXd::Ones(7), zeros = Eigen::VectorXd::Zero(7);
        const Eigen::VectorXd exact = bruteForce(p);
        for (const Eigen::VectorXd& x0 : {ones, zeros}) {
            const NnlsResult r = solveNnls(p.G, p.h, x0);
            ASSERT_TRUE(r.converged) << seed;
            EXPECT_GE(r.x.minCoeff(), 0.0);
            EXPECT_LT((r.x - exact).norm(), 1e-9 * (1 + exact.norm())) << seed;
            // KKT: zero gradient on the passive set, non-negative on the zero set.
            const Eigen::VectorXd g = p.G * r.x - p.h;
            for (int j = 0; j < 7; ++j) {
                if (r.x(j) > 0) EXPECT_NEAR(g(j), 0.0, 1e-9 * p.h.cwiseAbs().maxCoeff());
                else EXPECT_GE(g(j), -1e-9 * p.h.cwiseAbs().maxCoeff());
            }
        }
        withZeros += (exact.array() == 0).any();
    }
    EXPECT_GT(withZeros, 10);  // the constraints were active in many of them
}

TEST(Nnls, aFeasibleUnconstrainedSolutionTakesOneSolveFromAWarmStart) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Identity(5, 5) * 2.0;
    A(0, 1) = 0.3;
    const Eigen::VectorXd xTrue = (Eigen::VectorXd(5) << 1.0, 0.9, 1.2, 1.1, 0.8).finished();
    const Eigen::MatrixXd G = A.transpose() * A;
    const Eigen::VectorXd h = G * xTrue;
    const NnlsResult r = solveNnls(G, h, Eigen::VectorXd::Ones(5));
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.solves, 1);
    EXPECT_LT((r.x - xTrue).norm(), 1e-12);
    EXPECT_THROW(solveNnls(G, h, Eigen::VectorXd::Ones(4)), std::logic_error);
}

}  // namespace
}  // namespace envlight
