// The exact inverse of the layer-averaged pressure Laplacian (see extruded_preconditioner.hpp).

#include "fluid/extruded_preconditioner.hpp"

#include "core/error.hpp"
#include "mesh/quarter_turn.hpp"

#include <algorithm>
#include <cblas.h>
#include <cmath>
#include <limits>

namespace tubebed::fluid {

namespace {

std::size_t idx(LocalIndex i) {
    return static_cast<std::size_t>(i);
}

bool close(Real a, Real b) {
    return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}

} // namespace

void ExtrudedPreconditioner::fail(const std::string& why) {
    if (reason_.empty())
        reason_ = why;
}

ExtrudedPreconditioner::ExtrudedPreconditioner(const fields::LocalMesh& mesh, bool use_symmetry,
                                               bool single_precision)
    : mesh_(&mesh), single_precision_(single_precision) {
    const mesh::Mesh& global = mesh.mesh();
    const parallel::Communicator& comm = mesh.comm();
    cpl_ = static_cast<std::size_t>(global.cellsPerLayer());
    layers_ = global.numLayers();
    const auto owned = idx(mesh.numOwned());
    // Each application costs 2 × cells per layer multiply-adds per cell (a V-cycle of GAMG a few
    // dozen): at 320 per layer it is half a V-cycle's time, at 2000 about three, which the fewer
    // iterations no longer repay; the start-up eigendecomposition grows as the cube.
    constexpr std::size_t max_cells_per_layer = 2000;
    if (cpl_ == 0 || layers_ < 2 ||
        cpl_ * static_cast<std::size_t>(layers_) != static_cast<std::size_t>(global.numCells()))
        fail("the mesh is not one cross-section extruded in layers");
    else if (cpl_ > max_cells_per_layer)
        fail("more than " + std::to_string(max_cells_per_layer) + " cells per layer");

    int lo = std::numeric_limits<int>::max(), hi = -1;
    if (reason_.empty()) {
        for (std::size_t l = 0; l < owned; ++l) {
            const auto layer =
                static_cast<int>(static_cast<std::size_t>(mesh.cell_global[l]) / cpl_);
            lo = std::min(lo, layer);
            hi = std::max(hi, layer);
        }
        if (hi < lo || static_cast<std::size_t>(hi - lo + 1) * cpl_ != owned)
            fail("a rank does not own whole layers (axial slab partitions only)");
    }
    // The slabs in rank order, so that the gathered layers are the tube's from the bottom.
    const std::vector<int> firsts = comm.allgather(reason_.empty() ? lo : -1);
    const std::vector<int> lasts = comm.allgather(reason_.empty() ? hi : -1);
    for (std::size_t r = 0; r < firsts.size(); ++r) {
        const int expected = r == 0 ? 0 : lasts[r - 1] + 1;
        if (firsts[r] != expected || lasts[r] < firsts[r])
            fail("the slabs are not in rank order or a rank owns no layer");
    }
    if (!firsts.empty() && lasts.back() != layers_ - 1)
        fail("the slabs do not cover the tube");
    if (comm.max(reason_.empty() ? 0 : 1) > 0) {
        fail("another rank cannot use it");
        return;
    }
    first_layer_ = lo;
    my_layers_ = hi - lo + 1;
    for (std::size_t r = 0; r < firsts.size(); ++r) {
        counts_.push_back(
            static_cast<int>(static_cast<std::size_t>(lasts[r] - firsts[r] + 1) * cpl_));
        displacements_.push_back(static_cast<int>(static_cast<std::size_t>(firsts[r]) * cpl_));
    }

    const auto& z = global.layerZ();
    height_.resize(static_cast<std::size_t>(layers_));
    for (int k = 0; k < layers_; ++k)
        height_[static_cast<std::size_t>(k)] =
            z[static_cast<std::size_t>(k) + 1] - z[static_cast<std::size_t>(k)];
    const auto layerOf = [&](LocalIndex l) {
        return static_cast<int>(static_cast<std::size_t>(mesh.cell_global[idx(l)]) / cpl_);
    };
    const auto sectionOf = [&](LocalIndex l) {
        return static_cast<std::size_t>(mesh.cell_global[idx(l)]) % cpl_;
    };
    position_.resize(owned);
    const auto n = static_cast<Eigen::Index>(cpl_);
    Eigen::VectorXd area = Eigen::VectorXd::Zero(n);
    for (std::size_t l = 0; l < owned; ++l) {
        const auto layer = static_cast<std::size_t>(layerOf(static_cast<LocalIndex>(l)));
        const std::size_t q = sectionOf(static_cast<LocalIndex>(l));
        position_[l] = q + cpl_ * (layer - static_cast<std::size_t>(first_layer_));
    }
    layer_ordered_ = true;
    for (std::size_t l = 0; l < owned; ++l)
        layer_ordered_ = layer_ordered_ && position_[l] == l;
    // The cross-section from the replicated mesh's first layer, the same on every rank to the
    // bit: the modes of a symmetric cross-section come in degenerate pairs, whose basis would
    // otherwise differ between ranks with the round-off.
    for (std::size_t q = 0; q < cpl_; ++q)
        area[static_cast<Eigen::Index>(q)] = global.cellVolumes()[q] / height_[0];
    Eigen::MatrixXd a_xy = Eigen::MatrixXd::Zero(n, n);
    for (GlobalId f = 0; f < global.numInternalFaces(); ++f) {
        const auto o = static_cast<std::size_t>(global.owner()[static_cast<std::size_t>(f)]);
        const auto nb = static_cast<std::size_t>(global.neighbour()[static_cast<std::size_t>(f)]);
        if (o >= cpl_ || nb >= cpl_)
            continue;
        const Vec3& s = global.faceAreaVectors()[static_cast<std::size_t>(f)];
        const Vec3 d = global.cellCentres()[nb] - global.cellCentres()[o];
        const Real s2 = s.squaredNorm();
        // As fields::LocalMesh's face_delta, per unit height.
        const Real per_height =
            s2 / std::max(d.dot(s), 0.05 * d.norm() * std::sqrt(s2)) / height_[0];
        const auto i = static_cast<Eigen::Index>(o), j = static_cast<Eigen::Index>(nb);
        a_xy(i, i) += per_height;
        a_xy(j, j) += per_height;
        a_xy(i, j) -= per_height;
        a_xy(j, i) -= per_height;
    }
    for (std::size_t l = 0; l < owned; ++l)
        if (!close(mesh.volume[l] /
                       height_[static_cast<std::size_t>(layerOf(static_cast<LocalIndex>(l)))],
                   area[static_cast<Eigen::Index>(sectionOf(static_cast<LocalIndex>(l)))]))
            fail("the layers' cross-sections differ");

    // Every lateral face of this rank's layers checked against the first layer's; the axial
    // factors per layer pair and the outlet's, counted where the face's owner is owned (each
    // face once over the ranks).
    const std::size_t faces = mesh.numFaces();
    lateral_layer_.assign(faces, -1);
    axial_layer_.assign(faces, -1);
    const auto L = static_cast<std::size_t>(layers_);
    // Per layer: Σ g_f lateral; per pair: Σ g_f and Σ g_f / area; the outlet's two; then the
    // faces per pair and the outlet's, appended below.
    std::vector<double> sums(3 * L + 3, 0.0);
    const LocalIndex owned_cells = mesh.numOwned();
    for (std::size_t f = 0; f < faces; ++f) {
        const LocalIndex o = mesh.face_owner[f], nb = mesh.face_neighbour[f];
        if (o >= owned_cells)
            continue;
        const int lo_layer = layerOf(o), ln_layer = layerOf(nb);
        const std::size_t qo = sectionOf(o), qn = sectionOf(nb);
        const Real g = mesh.face_delta[f];
        if (lo_layer == ln_layer) {
            lateral_layer_[f] = lo_layer;
            sums[static_cast<std::size_t>(lo_layer)] += g;
        } else if (qo == qn && std::abs(lo_layer - ln_layer) == 1) {
            const auto lower = static_cast<std::size_t>(std::min(lo_layer, ln_layer));
            axial_layer_[f] = static_cast<int>(lower);
            sums[L + lower] += g;
            sums[2 * L + lower] += g / area[static_cast<Eigen::Index>(qo)];
        } else {
            fail("a face joins cells that are neither in one layer nor in one column");
        }
    }
    for (std::size_t f = 0; f < faces && reason_.empty(); ++f) {
        if (lateral_layer_[f] < 0)
            continue;
        const auto i = static_cast<Eigen::Index>(sectionOf(mesh.face_owner[f]));
        const auto j = static_cast<Eigen::Index>(sectionOf(mesh.face_neighbour[f]));
        const Real per_height =
            mesh.face_delta[f] / height_[static_cast<std::size_t>(lateral_layer_[f])];
        if (!close(-a_xy(i, j), per_height))
            fail("the layers' lateral faces differ");
    }
    face_bin_.resize(faces);
    for (std::size_t f = 0; f < faces; ++f)
        face_bin_[f] = static_cast<LocalIndex>(lateral_layer_[f] >= 0 ? lateral_layer_[f]
                                               : axial_layer_[f] >= 0 ? layers_ + axial_layer_[f]
                                                                      : 2 * layers_);
    std::vector<double> counts(L + 1, 0.0);
    for (std::size_t f = 0; f < faces; ++f)
        if (axial_layer_[f] >= 0)
            counts[static_cast<std::size_t>(axial_layer_[f])] += 1;
    const fields::BoundaryFaces& out = mesh.boundary(mesh::Patch::outlet);
    for (std::size_t i = 0; i < out.size(); ++i) {
        if (layerOf(out.owner[i]) != layers_ - 1)
            fail("an outlet face is not on the top layer");
        sums[3 * L] += out.delta[i];
        sums[3 * L + 1] += out.delta[i] / area[static_cast<Eigen::Index>(sectionOf(out.owner[i]))];
        counts[L] += 1;
    }
    sums.insert(sums.end(), counts.begin(), counts.end());
    comm.sumInPlace(sums);
    lateral_geometry_.assign(sums.begin(), sums.begin() + static_cast<std::ptrdiff_t>(L));
    axial_geometry_.assign(sums.begin() + static_cast<std::ptrdiff_t>(L),
                           sums.begin() + static_cast<std::ptrdiff_t>(2 * L - 1));
    axial_factor_.resize(L - 1);
    const double* face_counts = sums.data() + 3 * L + 3;
    for (std::size_t k = 0; k + 1 < L; ++k) {
        if (face_counts[k] != static_cast<double>(cpl_))
            fail("a layer pair is not joined by one axial face per column");
        axial_factor_[k] = face_counts[k] > 0 ? sums[2 * L + k] / face_counts[k] : 0.0;
    }
    outlet_geometry_ = sums[3 * L];
    if (face_counts[L] != static_cast<double>(cpl_))
        fail("the outlet is not one face per column of the top layer");
    outlet_factor_ = face_counts[L] > 0 ? sums[3 * L + 1] / face_counts[L] : 0.0;
    // The axial and outlet factors must be the same in every column: checked on this rank's.
    for (std::size_t f = 0; f < faces && reason_.empty(); ++f)
        if (axial_layer_[f] >= 0 &&
            !close(mesh.face_delta[f] /
                       area[static_cast<Eigen::Index>(sectionOf(mesh.face_owner[f]))],
                   axial_factor_[static_cast<std::size_t>(axial_layer_[f])]))
            fail("the axial faces of a layer pair differ");
    for (std::size_t i = 0; i < out.size() && reason_.empty(); ++i)
        if (!close(out.delta[i] / area[static_cast<Eigen::Index>(sectionOf(out.owner[i]))],
                   outlet_factor_))
            fail("the outlet faces differ");
    if (comm.max(reason_.empty() ? 0 : 1) > 0) {
        fail("another rank cannot use it");
        return;
    }

    // A_xy V = M V Λ through S = M^{-1/2} A_xy M^{-1/2} = W Λ Wᵀ, V = M^{-1/2} W. Every rank
    // decomposes the same matrix with the same code: the same modes everywhere.
    const Eigen::VectorXd inverse_root = area.cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd s = inverse_root.asDiagonal() * a_xy * inverse_root.asDiagonal();
    if (!use_symmetry || !splitBySymmetry(global, inverse_root, s)) {
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(s);
        if (eigen.info() != Eigen::Success)
            throw InternalError("extruded preconditioner: eigendecomposition failed");
        modes_ = inverse_root.asDiagonal() * eigen.eigenvectors();
        eigenvalues_ = eigen.eigenvalues().cwiseMax(0.0);
    }
    inverse_pivot_.assign(cpl_ * L, 0.0);
    upper_.assign(cpl_ * L, 0.0);
    block_.assign(cpl_ * static_cast<std::size_t>(my_layers_), 0.0);
    modal_.assign(block_.size(), 0.0);
    gathered_.assign(cpl_ * L, 0.0);
    if (turn_)
        symmetric_.assign(block_.size(), 0.0);
    // The dense products in single precision, half the time of double's. The operator is an
    // approximation of A⁻¹ (the layer means) by far more than float's 6e-8; CG's residual and
    // its test stay A's own, in double, so a solve's accuracy does not depend on it (the
    // solver's tests converge to 1e-12 with it).
    if (single_precision_) {
        if (turn_)
            for (std::size_t b = 0; b < block_modes_.size(); ++b)
                single_modes_[b].assign(block_modes_[b].data(),
                                        block_modes_[b].data() + block_modes_[b].size());
        else
            single_modes_[0].assign(modes_.data(), modes_.data() + modes_.size());
        single_in_.assign(block_.size(), 0.0f);
        single_out_.assign(block_.size(), 0.0f);
    }
    available_ = true;
}

bool ExtrudedPreconditioner::splitBySymmetry(const mesh::Mesh& global,
                                             const Eigen::VectorXd& inverse_root,
                                             const Eigen::MatrixXd& s) {
    std::optional<mesh::QuarterTurn> turn = mesh::QuarterTurn::find(global);
    if (!turn)
        return false;
    // S commutes with the turn where the section has it: what couples two blocks is round-off.
    const auto parts = turn->split(s, 1e-10);
    if (!parts)
        return false;
    eigenvalues_.resize(static_cast<Eigen::Index>(cpl_));
    for (std::size_t b = 0; b < parts->size(); ++b) {
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen((*parts)[b]);
        if (eigen.info() != Eigen::Success)
            throw InternalError("extruded preconditioner: eigendecomposition failed");
        block_modes_[b] = eigen.eigenvectors();
        const mesh::QuarterTurn::Block& block = turn->blocks()[b];
        eigenvalues_.segment(block.offset, block.size) = eigen.eigenvalues().cwiseMax(0.0);
    }
    turn_ = std::move(turn);
    inverse_root_.assign(inverse_root.data(), inverse_root.data() + inverse_root.size());
    return true;
}

std::vector<int> ExtrudedPreconditioner::blockSizes() const {
    if (!turn_)
        return {static_cast<int>(cpl_)};
    std::vector<int> sizes;
    for (const mesh::QuarterTurn::Block& b : turn_->blocks())
        sizes.push_back(b.size);
    return sizes;
}

std::string ExtrudedPreconditioner::describeModes() const {
    std::string text = std::to_string(cpl_) + " cross-section modes";
    if (!turn_)
        return text;
    const std::vector<int> sizes = blockSizes();
    return text + " in blocks of " + std::to_string(sizes[0]) + ", " + std::to_string(sizes[1]) +
           " and " + std::to_string(sizes[2]) + " by the quarter-turn symmetry";
}

void ExtrudedPreconditioner::update(std::span<const Real> face_coefficient,
                                    std::span<const Real> outlet_coefficient) {
    TUBEBED_ASSERT(available_ && face_coefficient.size() == lateral_layer_.size());
    const auto L = static_cast<std::size_t>(layers_);
    // Per face its bin (no branch): a layer's lateral sum, a pair's axial one, or a last bin
    // for the faces counted on the other rank, dropped before the reduction. Four partial sums
    // per bin, taken by turns: consecutive faces share bins, and one sum would chain every
    // addition to the store before it.
    constexpr std::size_t ways = 4;
    const std::size_t bins = 2 * L + 1;
    std::vector<double>& partial = layer_sums_;
    partial.assign(ways * bins, 0.0);
    const std::size_t faces = face_coefficient.size();
    std::size_t f = 0;
    for (; f + ways <= faces; f += ways)
        for (std::size_t w = 0; w < ways; ++w)
            partial[w * bins + idx(face_bin_[f + w])] += face_coefficient[f + w];
    for (; f < faces; ++f)
        partial[idx(face_bin_[f])] += face_coefficient[f];
    std::vector<double> sums(2 * L, 0.0);
    for (std::size_t b = 0; b < 2 * L; ++b)
        sums[b] =
            (partial[b] + partial[bins + b]) + (partial[2 * bins + b] + partial[3 * bins + b]);
    for (const Real c : outlet_coefficient)
        sums[2 * L - 1] += c;
    mesh_->comm().sumInPlace(sums);
    // Per layer k: the lateral mean c_k h_k (times A_xy per unit height); per pair: the axial
    // mean c times g / area; the outlet's the same on the top layer.
    std::vector<Real> lateral(L), axial(L, 0.0);
    for (std::size_t k = 0; k < L; ++k)
        lateral[k] = lateral_geometry_[k] > 0 ? sums[k] / lateral_geometry_[k] * height_[k] : 0.0;
    for (std::size_t k = 0; k + 1 < L; ++k)
        axial[k] = sums[L + k] / axial_geometry_[k] * axial_factor_[k];
    const Real outlet = sums[2 * L - 1] / outlet_geometry_ * outlet_factor_;
    // Layer by layer, every mode at once: the elimination's chain runs along the tube, and the
    // modes' divisions are independent of each other.
    upper_previous_.assign(cpl_, 0.0);
    const Real* lambda = eigenvalues_.data();
    for (std::size_t k = 0; k < L; ++k) {
        const Real shared = axial[k] + (k > 0 ? axial[k - 1] : 0.0) + (k + 1 == L ? outlet : 0.0);
        const Real below = k > 0 ? -axial[k - 1] : 0.0;
        const Real above = k + 1 < L ? -axial[k] : 0.0;
        Real* inverse = inverse_pivot_.data() + cpl_ * k;
        Real* upper = upper_.data() + cpl_ * k;
        bool bad = false;
        for (std::size_t m = 0; m < cpl_; ++m) {
            const Real pivot = lambda[m] * lateral[k] + shared - below * upper_previous_[m];
            bad |= !(pivot > 0);
            inverse[m] = 1.0 / pivot;
            upper[m] = above / pivot;
            upper_previous_[m] = upper[m];
        }
        if (bad)
            for (std::size_t m = 0; m < cpl_; ++m)
                if (!(inverse[m] > 0 && std::isfinite(inverse[m])))
                    throw Fault("extruded preconditioner: pivot " + std::to_string(1 / inverse[m]) +
                                " at mode " + std::to_string(m) + ", layer " + std::to_string(k) +
                                " (the pressure matrix's face coefficients are not positive)");
    }
    axial_coupling_ = std::move(axial);
}

void ExtrudedPreconditioner::blockProducts(bool into_modes, const double* in, double* out,
                                           int columns) const {
    // Per block (one when dense): out = Wᵀ in into the modes, W in back; n × columns, by column.
    const auto n = static_cast<int>(cpl_);
    const std::size_t values = cpl_ * static_cast<std::size_t>(columns);
    const CBLAS_TRANSPOSE order = into_modes ? CblasTrans : CblasNoTrans;
    const std::size_t blocks = turn_ ? block_modes_.size() : 1;
    const auto block = [&](std::size_t k) {
        return turn_ ? std::pair{turn_->blocks()[k].size, turn_->blocks()[k].offset}
                     : std::pair{n, 0};
    };
    if (single_precision_) {
        std::copy(in, in + values, single_in_.begin());
        for (std::size_t k = 0; k < blocks; ++k) {
            const auto [size, offset] = block(k);
            cblas_sgemm(CblasColMajor, order, CblasNoTrans, size, columns, size, 1.0f,
                        single_modes_[k].data(), size, single_in_.data() + offset, n, 0.0f,
                        single_out_.data() + offset, n);
        }
        std::copy(single_out_.begin(), single_out_.begin() + static_cast<std::ptrdiff_t>(values),
                  out);
        return;
    }
    for (std::size_t k = 0; k < blocks; ++k) {
        const auto [size, offset] = block(k);
        const double* modes = turn_ ? block_modes_[k].data() : modes_.data();
        cblas_dgemm(CblasColMajor, order, CblasNoTrans, size, columns, size, 1.0, modes, size,
                    in + offset, n, 0.0, out + offset, n);
    }
}

void ExtrudedPreconditioner::apply(std::span<const double> r, std::span<double> z) const {
    TUBEBED_ASSERT(available_ && r.size() == position_.size() && z.size() == position_.size());
    const int columns = my_layers_;
    // Cells in layer order: where the local order is that already (slabs numbered so), no copy.
    const double* cells = r.data();
    if (!layer_ordered_) {
        for (std::size_t l = 0; l < r.size(); ++l)
            block_[position_[l]] = r[l];
        cells = block_.data();
    }
    // Into the modes: Vᵀ R, one column per layer of this rank.
    const bool alone = counts_.size() == 1;
    double* modal = alone ? gathered_.data() : modal_.data();
    if (turn_) {
        turn_->toSymmetry(cells, symmetric_.data(), columns, inverse_root_.data());
        blockProducts(true, symmetric_.data(), modal, columns);
    } else {
        blockProducts(true, cells, modal, columns);
    }
    if (!alone)
        mesh_->comm().allgatherv(modal_, gathered_, counts_, displacements_);
    // Thomas along the tube for every mode at once (mode fastest: contiguous inner loops).
    const auto L = static_cast<std::size_t>(layers_);
    double* g = gathered_.data();
    for (std::size_t m = 0; m < cpl_; ++m)
        g[m] *= inverse_pivot_[m];
    for (std::size_t k = 1; k < L; ++k) {
        const Real below = -axial_coupling_[k - 1];
        double* row = g + cpl_ * k;
        const double* previous = row - cpl_;
        const Real* inverse = inverse_pivot_.data() + cpl_ * k;
        for (std::size_t m = 0; m < cpl_; ++m)
            row[m] = (row[m] - below * previous[m]) * inverse[m];
    }
    for (std::size_t k = L - 1; k-- > 0;) {
        double* row = g + cpl_ * k;
        const double* next = row + cpl_;
        const Real* upper = upper_.data() + cpl_ * k;
        for (std::size_t m = 0; m < cpl_; ++m)
            row[m] -= upper[m] * next[m];
    }
    // Back to the cells of this rank's layers: V Ẑ.
    const double* mine = g + cpl_ * static_cast<std::size_t>(first_layer_);
    double* out = layer_ordered_ ? z.data() : block_.data();
    if (turn_) {
        blockProducts(false, mine, symmetric_.data(), columns);
        turn_->fromSymmetry(symmetric_.data(), out, columns, inverse_root_.data());
    } else {
        blockProducts(false, mine, out, columns);
    }
    if (!layer_ordered_)
        for (std::size_t l = 0; l < z.size(); ++l)
            z[l] = block_[position_[l]];
}

} // namespace tubebed::fluid
