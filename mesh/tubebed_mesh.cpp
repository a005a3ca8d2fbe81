// tubebed-mesh: builds the O-grid tube mesh from a spec file and writes the mesh file.
//   tubebed-mesh SPEC.yaml -o FILE.h5
// Prints the cell count, the quality figures and the time it took. Bad input (unreadable or
// invalid spec, unwritable output) ends with "error: …" on stderr and exit status 2.

#include "config/case.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "io/case_mesh.hpp"
#include "io/mesh_file.hpp"
#include "mesh/ogrid.hpp"

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

namespace {

constexpr const char* usage = R"(usage: tubebed-mesh SPEC.yaml -o FILE.h5

Builds the O-grid tube mesh described by SPEC.yaml (keys: diameter, length, core_cells,
radial_cells, axial_layers, radial_grading, core_fraction) and writes it to FILE.h5
(layout: docs/mesh-file.md). Prints the cell count, the mesh quality and the time taken.

options:
  -o, --output FILE   the mesh file to write (required)
  -h, --help          this text
)";

struct Arguments {
    std::string spec_path;
    std::string output_path;
    bool help = false;
};

Arguments parseArguments(int argc, char** argv) {
    Arguments arguments;
    std::vector<std::string> words(argv + 1, argv + argc);
    for (std::size_t i = 0; i < words.size(); ++i) {
        const std::string& word = words[i];
        if (word == "-h" || word == "--help") {
            arguments.help = true;
        } else if (word == "-o" || word == "--output") {
            if (i + 1 >= words.size())
                throw tubebed::InputError(word + " needs a file name");
            arguments.output_path = words[++i];
        } else if (!word.empty() && word[0] == '-') {
            throw tubebed::InputError("unknown option " + word + " (see --help)");
        } else if (arguments.spec_path.empty()) {
            arguments.spec_path = word;
        } else {
            throw tubebed::InputError("more than one spec file given: " + arguments.spec_path +
                                      ", " + word);
        }
    }
    if (!arguments.help && arguments.spec_path.empty())
        throw tubebed::InputError("no spec file given (usage: tubebed-mesh SPEC.yaml -o FILE.h5)");
    if (!arguments.help && arguments.output_path.empty())
        throw tubebed::InputError("no output file given (-o FILE.h5)");
    return arguments;
}

int run(const Arguments& arguments) {
    using namespace tubebed;
    const mesh::OGridSpec spec = io::toOGridSpec(config::loadMeshSpec(arguments.spec_path));
    const double start = wallSeconds();
    const mesh::Mesh tube = mesh::buildOGrid(spec);
    const double built = wallSeconds();
    io::writeMeshFile(arguments.output_path, tube);
    const double written = wallSeconds();
    const mesh::MeshQuality quality = tube.quality();

    std::printf("mesh %s: %lld cells (%lld per layer x %d layers), %lld faces, %lld points\n",
                arguments.output_path.c_str(), static_cast<long long>(quality.cells),
                static_cast<long long>(tube.cellsPerLayer()), tube.numLayers(),
                static_cast<long long>(tube.numFaces()), static_cast<long long>(tube.numPoints()));
    std::printf("  min volume             %.6e m^3\n", quality.min_volume);
    std::printf("  max aspect ratio       %.3f\n", quality.max_aspect_ratio);
    std::printf("  max non-orthogonality  %.2f deg\n", quality.max_non_orthogonality_deg);
    std::printf("  max skewness           %.4f\n", quality.max_skewness);
    std::printf("  time to mesh           %.3f s (write %.3f s)\n", built - start, written - built);
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    try {
        const Arguments arguments = parseArguments(argc, argv);
        if (arguments.help) {
            std::cout << usage;
            return 0;
        }
        return run(arguments);
    } catch (const tubebed::InputError& error) {
        std::cerr << "error: " << error.what() << '\n';
        return tubebed::exit_input_error;
    } catch (const std::exception& error) {
        std::cerr << "internal error: " << error.what() << '\n';
        return 1;
    }
}
