#pragma once
// A minimal multi-rank DEM loop for the tests (the application has its own): particles belong
// to the rank owning the mesh cell of their centre; at every neighbour rebuild (any rank's
// particle moved more than half the skin) they migrate, are sorted by bin, get their ghosts
// through GhostPlan, and the DEM rebuilds its pair list; otherwise only the ghosts' positions,
// velocities and spins are refreshed, the forces that read no ghost computed meanwhile as the
// application does (or, overlap false, after the refresh).

#include "dem/dem_system.hpp"
#include "mesh/mesh.hpp"
#include "parallel/communicator.hpp"
#include "parallel/ghosts.hpp"
#include "parallel/migration.hpp"
#include "parallel/partition.hpp"
#include "particles/neighbours.hpp"

#include <memory>
#include <vector>

namespace tubebed::testing {

class ParallelDem {
public:
    ParallelDem(const parallel::Communicator& comm, const mesh::Mesh& mesh,
                const parallel::Partition& partition, const dem::DemSettings& settings,
                const dem::TubeWalls& walls, particles::ParticleStore& store)
        : comm_(comm), mesh_(mesh), partition_(partition), store_(store),
          dem_(settings, walls, store) {
        std::vector<parallel::CellBox> boxes(static_cast<std::size_t>(mesh.numCells()));
        for (std::size_t c = 0; c < boxes.size(); ++c)
            boxes[c] = {mesh.cellLo()[c], mesh.cellHi()[c]};
        regions_ = std::make_unique<parallel::GhostRegions>(comm, partition, boxes,
                                                            dem_.interactionRange());
        redistribute();
        dem_.initialize();
    }

    void setOverlap(bool overlap) { overlap_ = overlap; }

    // The application's sub-step loop (src/app/coupled_run.cpp), with its rebuild schedule.
    void step() {
        dem_.beginStep();
        bool rebuild = false;
        if (schedule_.checkDue()) {
            const dem::MotionSinceRebuild local = dem_.motionSinceRebuild();
            const Vec3 largest = comm_.max(Vec3(local.displacement, local.speed, 0));
            rebuild = schedule_.rebuildAfter({largest.x(), largest.y()}, dem_.settings().skin,
                                             dem_.timeStep());
        }
        if (rebuild) {
            dem_.storeHistory();
            redistribute();
            dem_.rebuildNeighbours();
        } else if (overlap_) {
            plan_.startGather(store_);
            dem_.computeOwnedForces();
            plan_.finishGather(store_);
        } else {
            plan_.gather(store_);
        }
        dem_.finishStep();
    }

    dem::DemSystem& dem() { return dem_; }

private:
    void redistribute() {
        std::vector<int> destination(store_.numOwned(), comm_.rank());
        store_.clearGhosts();
        for (std::size_t i = 0; i < store_.numOwned(); ++i) {
            const GlobalId cell = mesh_.locateNearest(store_.position[i]);
            if (cell >= 0)
                destination[i] = partition_.owner[static_cast<std::size_t>(cell)];
        }
        parallel::migrate(comm_, store_, destination);
        particles::sortOwnedByBin(store_, dem_.interactionRange());
        plan_ = parallel::GhostPlan::build(comm_, store_, *regions_, dem_.interactionRange());
    }

    parallel::Communicator comm_;
    const mesh::Mesh& mesh_;
    const parallel::Partition& partition_;
    particles::ParticleStore& store_;
    dem::DemSystem dem_;
    std::unique_ptr<parallel::GhostRegions> regions_;
    parallel::GhostPlan plan_;
    dem::RebuildSchedule schedule_;
    bool overlap_ = true;
};

} // namespace tubebed::testing
