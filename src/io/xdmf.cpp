// XDMF 3 text for the particle and field snapshots (see xdmf.hpp).

#include "io/xdmf.hpp"

#include "core/error.hpp"
#include "io/hdf5_support.hpp"

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

namespace tubebed::io {
namespace {

// Shortest text that reads back as the same double.
std::string exactNumber(double value) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.17g", value);
    return text;
}

std::string header() {
    return "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
           "<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"3.0\">\n"
           "  <Domain>\n";
}

std::string footer() {
    return "    </Grid>\n"
           "  </Domain>\n"
           "</Xdmf>\n";
}

struct DataItem {
    const char* number_type; // Float, Int
    int precision;           // bytes
};
constexpr DataItem float64{"Float", 8};
constexpr DataItem int64{"Int", 8};
constexpr DataItem int32{"Int", 4};

std::string dataItem(DataItem type, std::int64_t rows, int columns, const std::string& h5_name,
                     const std::string& dataset, const char* indent) {
    std::ostringstream out;
    out << indent << "<DataItem Dimensions=\"" << rows;
    if (columns > 0)
        out << ' ' << columns;
    out << "\" NumberType=\"" << type.number_type << "\" Precision=\"" << type.precision
        << "\" Format=\"HDF\">" << h5_name << ':' << dataset << "</DataItem>\n";
    return out.str();
}

std::string attribute(const char* name, bool vector, const char* center, DataItem type,
                      std::int64_t rows, const std::string& h5_name, const std::string& dataset) {
    std::ostringstream out;
    out << "        <Attribute Name=\"" << name << "\" AttributeType=\""
        << (vector ? "Vector" : "Scalar") << "\" Center=\"" << center << "\">\n"
        << dataItem(type, rows, vector ? 3 : 0, h5_name, dataset, "          ")
        << "        </Attribute>\n";
    return out.str();
}

struct ParticleColumn {
    const char* name;
    bool vector;
    DataItem type;
};
constexpr std::array particle_columns = {
    ParticleColumn{"id", false, int64},           ParticleColumn{"species", false, int32},
    ParticleColumn{"radius", false, float64},     ParticleColumn{"position", true, float64},
    ParticleColumn{"velocity", true, float64},    ParticleColumn{"omega", true, float64},
    ParticleColumn{"force_fluid", true, float64}, ParticleColumn{"force_contact", true, float64},
};

} // namespace

std::string polyvertexDataset(std::int64_t count) {
    return "/polyvertex/n_" + std::to_string(count);
}

std::string particleGridXdmf(const std::string& h5_name, const XdmfParticleStep& step) {
    const std::string name = hdf5::stepGroupName(step.step);
    const std::string group = std::string(1, '/').append(name);
    std::ostringstream out;
    out << "      <Grid Name=\"" << name << "\" GridType=\"Uniform\">\n"
        << "        <Time Value=\"" << exactNumber(step.time) << "\"/>\n"
        << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << step.count
        << "\" NodesPerElement=\"1\">\n"
        << dataItem(int64, step.count, 0, h5_name, polyvertexDataset(step.count), "          ")
        << "        </Topology>\n"
        << "        <Geometry GeometryType=\"XYZ\">\n"
        << dataItem(float64, step.count, 3, h5_name, group + "/position", "          ")
        << "        </Geometry>\n";
    for (const ParticleColumn& column : particle_columns)
        out << attribute(column.name, column.vector, "Node", column.type, step.count, h5_name,
                         group + "/" + column.name);
    out << "      </Grid>\n";
    return out.str();
}

std::string fieldGridXdmf(const std::string& h5_name, std::int64_t num_points,
                          std::int64_t num_cells, const XdmfFieldStep& step) {
    const std::string name = hdf5::stepGroupName(step.step);
    const std::string group = std::string(1, '/').append(name);
    std::ostringstream out;
    out << "      <Grid Name=\"" << name << "\" GridType=\"Uniform\">\n"
        << "        <Time Value=\"" << exactNumber(step.time) << "\"/>\n"
        << "        <Topology TopologyType=\"Hexahedron\" NumberOfElements=\"" << num_cells
        << "\">\n"
        << dataItem(int64, num_cells, 8, h5_name, "/mesh/cells", "          ")
        << "        </Topology>\n"
        << "        <Geometry GeometryType=\"XYZ\">\n"
        << dataItem(float64, num_points, 3, h5_name, "/mesh/points", "          ")
        << "        </Geometry>\n"
        << attribute("eps", false, "Cell", float64, num_cells, h5_name, group + "/eps")
        << attribute("U", true, "Cell", float64, num_cells, h5_name, group + "/U")
        << attribute("p", false, "Cell", float64, num_cells, h5_name, group + "/p")
        << "      </Grid>\n";
    return out.str();
}

std::string temporalCollectionXdmf(const std::string& name, const std::string& grids) {
    return header() + "    <Grid Name=\"" + name +
           "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n" + grids + footer();
}

std::string particlesXdmf(const std::string& h5_name, std::span<const XdmfParticleStep> steps) {
    std::string grids;
    for (const XdmfParticleStep& step : steps)
        grids += particleGridXdmf(h5_name, step);
    return temporalCollectionXdmf("particles", grids);
}

std::string fieldsXdmf(const std::string& h5_name, std::int64_t num_points, std::int64_t num_cells,
                       std::span<const XdmfFieldStep> steps) {
    std::string grids;
    for (const XdmfFieldStep& step : steps)
        grids += fieldGridXdmf(h5_name, num_points, num_cells, step);
    return temporalCollectionXdmf("fields", grids);
}

XdmfSidecar::XdmfSidecar(std::string path, std::string collection_name)
    : path_(std::move(path)), name_(std::move(collection_name)) {
    rewrite();
}

XdmfSidecar::~XdmfSidecar() {
    try {
        update();
    } catch (const std::exception&) {
        // The HDF5 files hold the data; a stale sidecar only lists fewer snapshots.
    }
}

void XdmfSidecar::add(const std::string& grid) {
    grids_ += grid;
    current_ = false;
    const double since =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_rewrite_).count();
    if (grids_.size() < always_rewrite_below || since >= max_lag_seconds)
        rewrite();
}

void XdmfSidecar::update() {
    if (!current_)
        rewrite();
}

void XdmfSidecar::rewrite() {
    writeFileAtomically(path_, temporalCollectionXdmf(name_, grids_));
    current_ = true;
    last_rewrite_ = std::chrono::steady_clock::now();
}

void writeFileAtomically(const std::string& path, const std::string& text) {
    const std::string temporary = path + ".tmp";
    {
        std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
        out << text;
        out.flush();
        if (!out)
            throw Fault("cannot write '" + temporary + "': " + std::strerror(errno));
    }
    std::error_code error;
    std::filesystem::rename(temporary, path, error);
    if (error)
        throw Fault("cannot rename '" + temporary + "' to '" + path + "': " + error.message());
}

} // namespace tubebed::io
