#pragma once
// XDMF 3 sidecars that let ParaView (and VisIt) open particles.h5 and fields.h5 directly as
// time series: particles as points (Polyvertex) with every column as a point attribute, fields
// as hexahedra with ε, U and p as cell attributes. The text only points into the HDF5 files.
// It is rewritten whole and atomically (a temporary file renamed over the old one), so it is
// valid at every moment and lists only snapshots that are complete on disk. Its size grows
// with the snapshots (2.5 kB each), so rewriting it after every snapshot would cost O(n²)
// over a run (10 GB for 3000 snapshots); XdmfSidecar rewrites it after every snapshot while it
// is small and at most every max_lag_seconds of wall time beyond, and when asked.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace tubebed::io {

struct XdmfParticleStep {
    std::int64_t step = 0;
    double time = 0;
    std::int64_t count = 0; // particles in the snapshot
};

struct XdmfFieldStep {
    std::int64_t step = 0;
    double time = 0;
};

// The dataset 0, 1, ..., count-1 (int64) that particles.h5 holds for every particle count it
// has used: the vertex cells of a snapshot of `count` particles (ParaView's XDMF reader makes
// no cells of a Polyvertex topology without one, and most filters need cells).
std::string polyvertexDataset(std::int64_t count);

// h5_name: the HDF5 file name relative to the sidecar (they live in the same folder).
std::string particlesXdmf(const std::string& h5_name, std::span<const XdmfParticleStep> steps);
std::string fieldsXdmf(const std::string& h5_name, std::int64_t num_points, std::int64_t num_cells,
                       std::span<const XdmfFieldStep> steps);

// The pieces, for writers that keep the grids of the earlier snapshots as text (so that a
// snapshot costs one new grid, not the formatting of all of them): one snapshot's grid, and
// the document around a sequence of grids.
std::string particleGridXdmf(const std::string& h5_name, const XdmfParticleStep& step);
std::string fieldGridXdmf(const std::string& h5_name, std::int64_t num_points,
                          std::int64_t num_cells, const XdmfFieldStep& step);
std::string temporalCollectionXdmf(const std::string& name, const std::string& grids);

// One sidecar file and the grids it lists.
class XdmfSidecar {
public:
    static constexpr std::size_t always_rewrite_below = 256 * 1024; // bytes (~100 snapshots)
    static constexpr double max_lag_seconds = 2.0;

    // Writes the empty collection. Throws Fault if the file cannot be written.
    XdmfSidecar(std::string path, std::string collection_name);
    XdmfSidecar(const XdmfSidecar&) = delete;
    XdmfSidecar& operator=(const XdmfSidecar&) = delete;
    // Brings the file up to date; an error here is lost (destructors must not throw).
    ~XdmfSidecar();

    // Adds a snapshot's grid; rewrites the file unless that would be early (see above).
    void add(const std::string& grid);
    // Rewrites the file now if it lags (before a checkpoint, at the end of a run).
    void update();

    const std::string& path() const { return path_; }
    bool current() const { return current_; }

private:
    void rewrite();

    std::string path_;
    std::string name_;
    std::string grids_;
    bool current_ = true;
    std::chrono::steady_clock::time_point last_rewrite_;
};

// Writes `text` to path + ".tmp" and renames it to path, so readers never see half a file.
// Throws Fault if that fails.
void writeFileAtomically(const std::string& path, const std::string& text);

} // namespace tubebed::io
