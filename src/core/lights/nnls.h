// Non-negative least squares in normal-equation form:
//     minimise  1/2 x^T G x - h^T x   subject to x >= 0,
// G symmetric positive definite (A^T A plus a ridge), h = A^T b. The minimiser of
// ||A x - b||^2 over x >= 0 is the same x.
//
// Why hand-written: Debian 12's Eigen is 3.4.0, whose unsupported/ tree has no NNLS module
// (Eigen's NNLS arrived after 3.4); no other Debian 12 C/C++ package ships one (r-cran-nnls is
// R's). The linear algebra (the dense Gram products and the Cholesky solves) is Eigen's; only
// Lawson & Hanson's active-set loop (1974, ch. 23) is written here, started from a feasible x0
// with its positive entries passive (Bro & de Jong 1997's warm start): from x0 = 1 (a light set's
// own scales) the unconstrained solution is usually feasible and one solve ends it.
#pragma once

#include <Eigen/Core>

namespace envlight {

struct NnlsResult {
    Eigen::VectorXd x;
    int solves = 0;      // Cholesky factorisations of a passive block
    int iterations = 0;  // outer (KKT) iterations
    bool converged = false;
};

// x0: feasible (>= 0) start, size G.rows(); maxIterations bounds the outer loop (each adds one
// variable to the passive set). Converged means the KKT conditions hold to tolerance:
// x >= 0, gradient g = G x - h >= -tol on the zero set and |g| <= tol on the passive set, with
// tol = 1e-10 * max |h|.
NnlsResult solveNnls(const Eigen::MatrixXd& G, const Eigen::VectorXd& h, const Eigen::VectorXd& x0,
                     int maxIterations = -1);

}  // namespace envlight
