#include "core/lights/refit.h"

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/frame.h"
#include "core/lights/nnls.h"
#include "core/timing.h"

namespace envlight {

namespace {

IrradianceOptions fitIrradianceOptions(const RefitOptions& o) {
    IrradianceOptions io;
    io.weighting = o.weighting;
    io.maxExactPixels = o.maxSources;
    io.threads = o.threads;
    return io;
}
}  // namespace

const char* refitName(Refit r) { return r == Refit::Irradiance ? "irradiance" : "none"; }

std::optional<Refit> parseRefit(std::string_view s) {
    if (s == "none") return Refit::None;
    if (s == "irradiance") return Refit::Irradiance;
    return std::nullopt;
}

std::string RefitStats::summary() const {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "refit irradiance: energy %+.3f%%, fit rel-RMS %.4g -> %.4g (%d normals), scales %.3f..%.3f, %d zeroed, "
                  "%.1f ms%s",
                  100.0 * energyChange, fitBefore, fitAfter, normals, minScale, maxScale, zeroed, solveMs,
                  converged ? "" : " (NNLS did not converge: best iterate kept)");
    return buf;
}

std::vector<glm::dvec3> refitNormals(int count) {
    // Any fixed rotation that maps the judging set's spiral off itself; this one turns 1 radian
    // about (1, 2, 3) / |(1, 2, 3)| (Rodrigues).
    const glm::dvec3 a = glm::normalize(glm::dvec3(1, 2, 3));
    const double c = std::cos(1.0), s = std::sin(1.0);
    std::vector<glm::dvec3> n = sphericalFibonacci(count);
    for (glm::dvec3& v : n) v = v * c + glm::cross(a, v) * s + a * glm::dot(a, v) * (1 - c);
    return n;
}

IrradianceRefit::IrradianceRefit(const EnvMap& map, const RefitOptions& options)
    : options_(options), ref_([&] {
          const auto t0 = Clock::now();
          IrradianceReference r(map, refitNormals(options.normals), fitIrradianceOptions(options));
          setupMs_ = msSince(t0);
          return r;
      }()) {}

std::vector<Light> IrradianceRefit::apply(const std::vector<Light>& lights, RefitStats* stats) const {
    const auto t0 = Clock::now();
    const std::vector<glm::dvec3>& normals = ref_.normals();
    const auto& emap = ref_.irradiance();
    const Eigen::Index K = Eigen::Index(normals.size()), N = Eigen::Index(lights.size());
    RefitStats st;
    st.lights = int(N);
    st.normals = int(K);
    std::vector<Light> out = lights;
    if (N == 0) {
        if (stats) *stats = st;
        return out;
    }

    // Targets per channel (Y, R, G, B) and their weights (refit.h).
    Eigen::MatrixXd B(K, 4);
    for (Eigen::Index k = 0; k < K; ++k) {
        const auto& e = emap[size_t(k)];
        B(k, 0) = luminance(e[0], e[1], e[2]);
        for (int c = 0; c < 3; ++c) B(k, c + 1) = e[size_t(c)];
    }
    double w[4];
    for (int c = 0; c < 4; ++c) {
        const double ss = B.col(c).squaredNorm();
        const double share = c == 0 ? 1.0 : options_.colourWeight / 3.0;
        w[c] = ss > 0 ? share / ss : 0.0;
    }
    Eigen::MatrixXd rgb(N, 4);  // per light: Y, R, G, B
    for (Eigen::Index j = 0; j < N; ++j) {
        const Light& l = lights[size_t(j)];
        rgb(j, 0) = luminance(l.rgb[0], l.rgb[1], l.rgb[2]);
        for (int c = 0; c < 3; ++c) rgb(j, c + 1) = l.rgb[c];
    }

    Eigen::MatrixXd C(K, N);
    for (Eigen::Index j = 0; j < N; ++j) {
        const glm::dvec3 d = lights[size_t(j)].direction;
        for (Eigen::Index k = 0; k < K; ++k) C(k, j) = std::max(0.0, glm::dot(normals[size_t(k)], d));
    }
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(N, N);
    G.selfadjointView<Eigen::Lower>().rankUpdate(C.transpose());
    G = G.selfadjointView<Eigen::Lower>();
    const Eigen::MatrixXd CtB = C.transpose() * B;  // N x 4

    Eigen::MatrixXd W = Eigen::MatrixXd::Zero(N, N);
    Eigen::VectorXd h = Eigen::VectorXd::Zero(N);
    for (int c = 0; c < 4; ++c) {
        W.noalias() += w[c] * rgb.col(c) * rgb.col(c).transpose();
        h += w[c] * rgb.col(c).cwiseProduct(CtB.col(c));
    }
    G = G.cwiseProduct(W);
    const double tiny = 1e-12 * G.diagonal().maxCoeff(), floor = 0.1 * G.diagonal().mean();
    for (Eigen::Index j = 0; j < N; ++j) {
        const double lambda = options_.ridge * std::max(G(j, j), floor) + tiny;
        G(j, j) += lambda;
        h(j) += lambda;
    }

    const NnlsResult r = solveNnls(G, h, Eigen::VectorXd::Ones(N));
    st.solves = r.solves;
    st.converged = r.converged;

    // Fit error (luminance) before and after, on the fit normals.
    const Eigen::VectorXd y = rgb.col(0);
    const double bn = B.col(0).norm();
    auto fitErr = [&](const Eigen::VectorXd& s) {
        const Eigen::VectorXd e = C * s.cwiseProduct(y) - B.col(0);
        return bn > 0 ? e.norm() / bn : e.norm();
    };
    st.fitBefore = fitErr(Eigen::VectorXd::Ones(N));
    st.fitAfter = fitErr(r.x);
    double yBefore = 0, yAfter = 0;
    st.minScale = r.x.minCoeff();
    st.maxScale = r.x.maxCoeff();
    for (Eigen::Index j = 0; j < N; ++j) {
        const double s = r.x(j);
        Light& l = out[size_t(j)];
        for (double& c : l.rgb) c *= s;
        l.luminance *= s;
        yBefore += y(j);
        yAfter += y(j) * s;
        if (s == 0 && y(j) > 0) ++st.zeroed;
    }
    st.energyChange = yBefore > 0 ? yAfter / yBefore - 1.0 : 0.0;
    st.solveMs = msSince(t0);
    if (stats) *stats = st;
    return out;
}

}  // namespace envlight
