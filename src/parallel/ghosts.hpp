#pragma once
// Ghost particles: copies of the particles near another rank's cells, so that each rank can
// compute every contact of its own particles. GhostRegions is built once per partition: for
// each point it answers "which other ranks own a cell whose bounding box is within d of here",
// through a uniform grid over the other ranks' cells that lie within max_distance of this
// rank's cells (the only ones an owned particle, whose centre is in an owned cell, can be
// near). GhostPlan is built at each neighbour-list rebuild: it sends each owned particle once
// to every such rank, appends the received ghosts after the owned particles, and keeps the
// lists so that gather() (positions, velocities, spins; every sub-step) and scatterAdd()
// (forces and torques back to the owners) cost one message per neighbour and no allocation.
// Neighbour ranks are those owning a cell within max_distance of one of ours: a symmetric
// relation, so counts are exchanged with the neighbours only.

#include "core/types.hpp"
#include "parallel/communicator.hpp"
#include "parallel/partition.hpp"
#include "particles/store.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace tubebed::parallel {

struct CellBox {
    Vec3 lo;
    Vec3 hi;
};

// Euclidean distance from a point to an axis-aligned box (0 inside).
Real distanceToBox(const Vec3& point, const CellBox& box);

namespace detail {
// Boxes binned in a uniform grid; each box is listed in every bin that it overlaps once
// grown by `grown_by`, so one bin holds every box within that distance of any point in it.
struct BoxBins {
    Vec3 lo = Vec3::Zero();
    Vec3 hi = Vec3::Zero(); // the grid covers [lo, hi]
    Real bin_size = 1;
    std::array<int, 3> dims{0, 0, 0};
    std::vector<std::size_t> start{0}; // CSR over bins into items
    std::vector<std::int32_t> items;   // box indices, ascending within a bin

    void build(std::span<const CellBox> boxes, Real grown_by);
    // Items of the bin holding `point`; empty outside the grid.
    std::span<const std::int32_t> near(const Vec3& point) const;
    // Calls visit(item) for the items of every bin that `box` overlaps until it returns true;
    // returns whether one did. An item may be visited more than once.
    template <typename Visit>
    bool anyOverlapping(const CellBox& box, Visit&& visit) const;
};
} // namespace detail

class GhostRegions {
public:
    // cell_boxes: per global cell. max_distance: the largest ghost distance that will be asked
    // for (the same on every rank; checked). Collective (one reduction).
    GhostRegions(const Communicator& comm, const Partition& partition,
                 std::span<const CellBox> cell_boxes, Real max_distance);

    Real maxDistance() const { return max_distance_; }
    // Ranks that may exchange ghosts with this one, ascending.
    std::span<const int> neighbourRanks() const { return neighbour_ranks_; }
    // Sets `ranks` to the other ranks owning a cell within `distance` (≤ maxDistance()) of
    // `point`, ascending. Exact for points inside this rank's cells' boxes.
    void ranksNear(const Vec3& point, Real distance, std::vector<int>& ranks) const;

    std::size_t numCandidateCells() const { return boxes_.size(); }

private:
    int me_ = 0;
    Real max_distance_ = 0;
    std::vector<int> neighbour_ranks_;
    // Other ranks' cells near ours, sorted by rank; binned in a uniform grid.
    std::vector<CellBox> boxes_;
    std::vector<int> box_rank_;
    detail::BoxBins bins_;
};

class GhostPlan {
public:
    struct Neighbour {
        int rank = -1;
        std::vector<LocalIndex> send; // owned particles copied to this rank
        std::size_t recv_first = 0;   // its ghosts: store entries numOwned() + [first, first+count)
        std::size_t recv_count = 0;
    };

    // Clears the store's ghosts and appends the new ones. Collective over the neighbours.
    static GhostPlan build(const Communicator& comm, particles::ParticleStore& store,
                           const GhostRegions& regions, Real distance);
    // Convenience for one-off use: builds the regions for this call only.
    static GhostPlan build(const Communicator& comm, particles::ParticleStore& store,
                           const Partition& partition, std::span<const CellBox> cell_boxes,
                           Real distance);

    // Copies the owners' position, velocity and omega into the ghosts.
    void gather(particles::ParticleStore& store);
    // The same in two halves, so that work reading no ghost can run between them: the first
    // sends the owned particles' columns (as they are now) and posts the receives, the second
    // waits and writes the ghosts. The ghosts must not be read, nor the store resized, between.
    void startGather(particles::ParticleStore& store);
    void finishGather(particles::ParticleStore& store);
    // Adds the ghosts' force and torque into their owners' and zeroes the ghosts'.
    void scatterAdd(particles::ParticleStore& store);

    std::span<const Neighbour> neighbours() const { return neighbours_; }
    std::size_t numSent() const { return total_send_; }
    std::size_t numGhosts() const { return total_recv_; }

private:
    void checkStore(const particles::ParticleStore& store) const;

    Communicator comm_;
    std::size_t num_owned_ = 0;
    std::size_t total_send_ = 0;
    std::size_t total_recv_ = 0;
    std::vector<Neighbour> neighbours_;
    std::vector<std::byte> send_buffer_;
    std::vector<std::byte> recv_buffer_;
    std::vector<MPI_Request> requests_;
    bool gather_started_ = false;
};

} // namespace tubebed::parallel
