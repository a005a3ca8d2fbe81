#pragma once
// The quarter-turn symmetry of an extruded mesh's cross-section, (x, y) → (−y, x) about the
// tube's axis, as the O-grids have it. An operator on the cross-section that commutes with the
// turn (a Laplacian, its inverse, its heat kernel) is block-diagonal in symmetry coordinates:
// per orbit of four cells (q, Rq, R²q, R³q) the even (1, 1, 1, 1)/2, odd (1, −1, 1, −1)/2 and
// pair (1, 0, −1, 0)/√2, (0, 1, 0, −1)/√2 combinations; a cell the turn fixes is even. The map
// Q (cells → coordinates) is orthogonal and costs O(cells), and the dense products in the three
// blocks of n/4, n/4 and n/2 rows cost 3/8 of one product over the whole section.

#include "core/types.hpp"
#include "mesh/mesh.hpp"

#include <Eigen/Dense>
#include <array>
#include <optional>
#include <vector>

namespace tubebed::mesh {

class QuarterTurn {
public:
    struct Block {
        int offset = 0, size = 0; // rows [offset, offset + size) of the symmetry coordinates
    };

    // The turn of the mesh's first layer when every cell centre lands on another's (to 1e-6 of
    // the cell's size) with the same volume and the cells form orbits of four (or are fixed);
    // none otherwise.
    static std::optional<QuarterTurn> find(const Mesh& mesh);

    int cells() const { return static_cast<int>(cells_); }
    // Even, odd and pair, in that order.
    const std::array<Block, 3>& blocks() const { return blocks_; }

    // Per column of `cells()` entries (in-layer cell order), contiguous: coordinates = Qᵀ
    // (scale ∘ cells), and back, cells = scale ∘ (Q coordinates); scale per cell, or none.
    void toSymmetry(const double* cells, double* coordinates, int columns,
                    const double* scale = nullptr) const;
    void fromSymmetry(const double* coordinates, double* cells, int columns,
                      const double* scale = nullptr) const;

    // The diagonal blocks of Qᵀ A Q for a cells() × cells() matrix, or none when A does not
    // commute with the turn: something larger than tolerance · max |A| couples two blocks.
    std::optional<std::array<Eigen::MatrixXd, 3>> split(const Eigen::MatrixXd& a,
                                                        Real tolerance) const;

private:
    QuarterTurn() = default;
    Eigen::MatrixXd map() const; // Q, dense: for split()

    std::size_t cells_ = 0;
    std::vector<std::array<std::size_t, 4>> orbits_;
    std::vector<std::size_t> fixed_;
    std::array<Block, 3> blocks_{};
};

} // namespace tubebed::mesh
