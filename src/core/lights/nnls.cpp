#include "core/lights/nnls.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace envlight {

namespace {

// z_P = G_PP^-1 h_P, z = 0 elsewhere.
Eigen::VectorXd solvePassive(const Eigen::MatrixXd& G, const Eigen::VectorXd& h, const std::vector<char>& passive) {
    std::vector<Eigen::Index> P;
    for (Eigen::Index j = 0; j < G.rows(); ++j)
        if (passive[size_t(j)]) P.push_back(j);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(G.rows());
    if (P.empty()) return z;
    const Eigen::MatrixXd Gpp = G(P, P);
    const Eigen::VectorXd hp = h(P);
    const Eigen::VectorXd zp = Gpp.llt().solve(hp);
    for (size_t i = 0; i < P.size(); ++i) z(P[i]) = zp(Eigen::Index(i));
    return z;
}

}  // namespace

NnlsResult solveNnls(const Eigen::MatrixXd& G, const Eigen::VectorXd& h, const Eigen::VectorXd& x0, int maxIterations) {
    const Eigen::Index n = G.rows();
    if (G.cols() != n || h.size() != n || x0.size() != n) throw std::logic_error("solveNnls: size mismatch");
    if (maxIterations < 0) maxIterations = 3 * int(n) + 10;
    NnlsResult r;
    r.x = x0.cwiseMax(0.0);
    const double tol = 1e-10 * std::max(h.cwiseAbs().maxCoeff(), 1e-300);
    std::vector<char> passive(static_cast<size_t>(n));
    for (Eigen::Index j = 0; j < n; ++j) passive[size_t(j)] = r.x(j) > 0;

    for (r.iterations = 0; r.iterations <= maxIterations; ++r.iterations) {
        // Inner loop: the passive block's unconstrained minimiser, stepping back to the boundary
        // of x >= 0 (and dropping the variables that reach it) until it is feasible. Every step
        // removes at least one variable, so it ends.
        for (;;) {
            const Eigen::VectorXd z = solvePassive(G, h, passive);
            ++r.solves;
            double alpha = 1.0;
            Eigen::Index limiting = -1;  // the variable that reaches 0 first
            for (Eigen::Index j = 0; j < n; ++j)
                if (passive[size_t(j)] && z(j) <= 0) {
                    const double a = r.x(j) / (r.x(j) - z(j));
                    if (limiting < 0 || a < alpha) alpha = a, limiting = j;
                }
            if (limiting < 0) {
                r.x = z;
                break;
            }
            r.x += alpha * (z - r.x);
            const double scale = r.x.cwiseAbs().maxCoeff();
            r.x(limiting) = 0;  // exactly, whatever the rounding of the step
            for (Eigen::Index j = 0; j < n; ++j)
                if (passive[size_t(j)] && r.x(j) <= 1e-14 * scale) {
                    passive[size_t(j)] = 0;
                    r.x(j) = 0;
                }
        }
        // KKT: on the zero set the objective must not fall by raising x_j (w_j = -g_j <= tol).
        const Eigen::VectorXd w = h - G * r.x;
        Eigen::Index best = -1;
        for (Eigen::Index j = 0; j < n; ++j)
            if (!passive[size_t(j)] && w(j) > tol && (best < 0 || w(j) > w(best))) best = j;
        if (best < 0) {
            r.converged = true;
            return r;
        }
        passive[size_t(best)] = 1;
    }
    return r;
}

}  // namespace envlight
