#pragma once
// Cell-field halo plan. A rank's local cells are its owned cells (ascending global id, local
// indices 0..numOwned()-1) followed by its halo cells: every cell within graph distance
// `depth` of an owned cell that another rank owns, sorted by owner rank, then global id. The
// halo cells received from one neighbour are therefore one contiguous block, which exchange()
// receives into directly. Every rank holds the graph and the partition, so the plan is derived
// without communication; verify() checks once that both sides agree.
//
// exchange() copies owned values to the other ranks' halos; sumToOwners() does the reverse
// (adds halo contributions into the owners' entries and zeroes the halos), for deposition.
// Buffers are allocated at build time (grown once if a call needs more components), so an
// exchange allocates nothing. Not thread-safe: one exchange at a time per plan.

#include "core/types.hpp"
#include "parallel/communicator.hpp"
#include "parallel/partition.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

namespace tubebed::parallel {

class HaloPlan {
public:
    struct Neighbour {
        int rank = -1;
        std::vector<LocalIndex> send; // owned local indices the neighbour needs, by global id
        LocalIndex recv_first = 0; // its block of halo cells: [recv_first, recv_first+recv_count)
        LocalIndex recv_count = 0;
    };

    static HaloPlan build(const Communicator& comm, const CsrGraph& graph,
                          const Partition& partition, int depth);

    int depth() const { return depth_; }
    LocalIndex numOwned() const { return num_owned_; }
    LocalIndex numHalo() const {
        return static_cast<LocalIndex>(local_to_global_.size()) - num_owned_;
    }
    LocalIndex numLocal() const { return static_cast<LocalIndex>(local_to_global_.size()); }
    std::int64_t globalOf(LocalIndex local) const {
        return local_to_global_[static_cast<std::size_t>(local)];
    }
    LocalIndex localOf(std::int64_t global) const; // -1 if the cell is neither owned nor halo
    std::span<const std::int64_t> localToGlobal() const { return local_to_global_; }
    std::span<const Neighbour> neighbours() const { return neighbours_; }

    // Exchanges the global ids of the send lists with the neighbours and throws InternalError
    // unless they match the receivers' halo blocks. Collective.
    void verify() const;

    // values: numLocal() entries of `components` consecutive values each. Collective over the
    // neighbours.
    template <typename T>
    void exchange(std::span<T> values, int components = 1) const {
        static_assert(std::is_trivially_copyable_v<T> || std::is_same_v<T, Vec3>);
        checkSize(values.size(), components);
        exchangeBytes(reinterpret_cast<std::byte*>(values.data()),
                      sizeof(T) * static_cast<std::size_t>(components));
    }

    const Communicator& comm() const { return comm_; }

    void sumToOwners(std::span<double> values, int components = 1) const;
    void sumToOwners(std::span<std::int64_t> values, int components = 1) const;
    void sumToOwners(std::span<Vec3> values) const;

private:
    void checkSize(std::size_t size, int components) const;
    void exchangeBytes(std::byte* values, std::size_t bytes_per_cell) const;
    template <typename T>
    void sumToOwnersImpl(T* values, int components) const;
    void reserveBuffer(std::size_t bytes) const;

    Communicator comm_;
    int depth_ = 0;
    LocalIndex num_owned_ = 0;
    std::vector<std::int64_t> local_to_global_;
    std::vector<LocalIndex> global_to_local_; // per global cell, -1 if absent
    std::vector<Neighbour> neighbours_;
    std::size_t total_send_ = 0;
    mutable std::vector<std::byte> buffer_; // packed send lists (exchange) or received halos (sum)
    mutable std::vector<MPI_Request> requests_;
};

} // namespace tubebed::parallel
