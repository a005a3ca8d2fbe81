// Reads "z radius species" lines from stdin and prints "z_top z_int" with 17 digits, so that
// tests/postproc can check that postproc computes the same numbers as the simulator.

#include "io/bed_heights.hpp"

#include <cstdio>
#include <iostream>
#include <vector>

int main() {
    std::vector<double> z, radius;
    std::vector<std::int32_t> species;
    double zi = 0, ri = 0;
    int si = 0;
    while (std::cin >> zi >> ri >> si) {
        z.push_back(zi);
        radius.push_back(ri);
        species.push_back(si);
    }
    const tubebed::io::BedHeights heights = tubebed::io::bedHeights(z, radius, species);
    std::printf("%.17g %.17g\n", heights.z_top, heights.z_int);
    return 0;
}
