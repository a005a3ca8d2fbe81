// The quarter-turn symmetry of a cross-section (see quarter_turn.hpp).

#include "mesh/quarter_turn.hpp"

#include <cmath>

namespace tubebed::mesh {

std::optional<QuarterTurn> QuarterTurn::find(const Mesh& mesh) {
    const auto n = static_cast<std::size_t>(mesh.cellsPerLayer());
    if (n == 0 || mesh.numLayers() < 1)
        return std::nullopt;
    const std::vector<Vec3>& centres = mesh.cellCentres();
    const std::vector<Real>& volumes = mesh.cellVolumes();
    // A cell's size from its volume and the layer's height.
    const Real height = mesh.layerZ()[1] - mesh.layerZ()[0];
    std::vector<std::size_t> turn(n);
    for (std::size_t q = 0; q < n; ++q) {
        const Vec3& c = centres[q];
        const GlobalId image = mesh.locateInSection(-c.y(), c.x());
        if (image < 0 || static_cast<std::size_t>(image) >= n)
            return std::nullopt;
        const auto r = static_cast<std::size_t>(image);
        const Real size = std::sqrt(volumes[q] / height);
        if (std::abs(centres[r].x() + c.y()) > 1e-6 * size ||
            std::abs(centres[r].y() - c.x()) > 1e-6 * size ||
            std::abs(volumes[r] - volumes[q]) > 1e-9 * volumes[q])
            return std::nullopt;
        turn[q] = r;
    }
    QuarterTurn result;
    result.cells_ = n;
    std::vector<bool> seen(n, false);
    for (std::size_t q = 0; q < n; ++q) {
        if (seen[q])
            continue;
        if (turn[q] == q) {
            result.fixed_.push_back(q);
            seen[q] = true;
            continue;
        }
        const std::array<std::size_t, 4> orbit{q, turn[q], turn[turn[q]], turn[turn[turn[q]]]};
        if (turn[orbit[3]] != q)
            return std::nullopt;
        for (std::size_t k = 0; k < 4; ++k) {
            if (seen[orbit[k]] || (k > 0 && orbit[k] == q))
                return std::nullopt;
            seen[orbit[k]] = true;
        }
        result.orbits_.push_back(orbit);
    }
    if (result.orbits_.empty())
        return std::nullopt;
    const auto n4 = static_cast<int>(result.orbits_.size());
    const auto nf = static_cast<int>(result.fixed_.size());
    result.blocks_ = {Block{0, n4 + nf}, Block{n4 + nf, n4}, Block{2 * n4 + nf, 2 * n4}};
    return result;
}

// Coordinates: even rows [0, n4) per orbit then the fixed cells, odd rows [n4 + nf, 2 n4 + nf),
// pair rows [2 n4 + nf, 3 n4 + nf) for (1, 0, −1, 0)/√2 and [3 n4 + nf, 4 n4 + nf) for
// (0, 1, 0, −1)/√2.
void QuarterTurn::toSymmetry(const double* cells, double* coordinates, int columns,
                             const double* scale) const {
    const std::size_t n4 = orbits_.size(), nf = fixed_.size();
    const std::size_t odd = n4 + nf, pair = 2 * n4 + nf;
    const Real root_half = std::sqrt(0.5);
    const auto at = [scale](const double* x, std::size_t q) {
        return scale != nullptr ? x[q] * scale[q] : x[q];
    };
    for (int c = 0; c < columns; ++c) {
        const double* x = cells + cells_ * static_cast<std::size_t>(c);
        double* y = coordinates + cells_ * static_cast<std::size_t>(c);
        for (std::size_t j = 0; j < n4; ++j) {
            const auto& o = orbits_[j];
            const double a = at(x, o[0]), b = at(x, o[1]), d = at(x, o[2]), e = at(x, o[3]);
            y[j] = 0.5 * ((a + d) + (b + e));
            y[odd + j] = 0.5 * ((a + d) - (b + e));
            y[pair + j] = root_half * (a - d);
            y[pair + n4 + j] = root_half * (b - e);
        }
        for (std::size_t f = 0; f < nf; ++f)
            y[n4 + f] = at(x, fixed_[f]);
    }
}

void QuarterTurn::fromSymmetry(const double* coordinates, double* cells, int columns,
                               const double* scale) const {
    const std::size_t n4 = orbits_.size(), nf = fixed_.size();
    const std::size_t odd = n4 + nf, pair = 2 * n4 + nf;
    const Real root_half = std::sqrt(0.5);
    for (int c = 0; c < columns; ++c) {
        const double* y = coordinates + cells_ * static_cast<std::size_t>(c);
        double* x = cells + cells_ * static_cast<std::size_t>(c);
        const auto put = [x, scale](std::size_t q, double value) {
            x[q] = scale != nullptr ? value * scale[q] : value;
        };
        for (std::size_t j = 0; j < n4; ++j) {
            const auto& o = orbits_[j];
            const double even = 0.5 * (y[j] + y[odd + j]), alternate = 0.5 * (y[j] - y[odd + j]);
            const double first = root_half * y[pair + j], second = root_half * y[pair + n4 + j];
            put(o[0], even + first);
            put(o[1], alternate + second);
            put(o[2], even - first);
            put(o[3], alternate - second);
        }
        for (std::size_t f = 0; f < nf; ++f)
            put(fixed_[f], y[n4 + f]);
    }
}

Eigen::MatrixXd QuarterTurn::map() const {
    const auto n = static_cast<Eigen::Index>(cells_);
    Eigen::MatrixXd q = Eigen::MatrixXd::Identity(n, n);
    Eigen::MatrixXd result(n, n);
    // Column k of Q is row k of Qᵀ: Qᵀ applied to the identity gives Qᵀ, whose transpose is Q.
    toSymmetry(q.data(), result.data(), static_cast<int>(n));
    return result.transpose();
}

std::optional<std::array<Eigen::MatrixXd, 3>> QuarterTurn::split(const Eigen::MatrixXd& a,
                                                                 Real tolerance) const {
    const auto n = static_cast<Eigen::Index>(cells_);
    if (a.rows() != n || a.cols() != n)
        return std::nullopt;
    const Eigen::MatrixXd q = map();
    Eigen::MatrixXd t = q.transpose() * a * q;
    std::array<Eigen::MatrixXd, 3> parts;
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
        const Block& block = blocks_[b];
        parts[b] = t.block(block.offset, block.offset, block.size, block.size);
        t.block(block.offset, block.offset, block.size, block.size).setZero();
    }
    if (t.cwiseAbs().maxCoeff() > tolerance * a.cwiseAbs().maxCoeff())
        return std::nullopt;
    return parts;
}

} // namespace tubebed::mesh
